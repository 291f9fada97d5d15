#!/bin/bash
# lane S (repo2, vanishing marks): the batch-size spread of TacForeSight on Wiping (runs_marks, seed 0), after lane R
export PYTHONPATH=/work/runs/repo2/src MUJOCO_GL=egl OMP_NUM_THREADS=1 MKL_NUM_THREADS=1
cd /work/runs/exp
until grep -q LANE_R_DONE lane_r.log; do sleep 30; done
/work/main/.venv/bin/python /work/runs/repo2/benchmarks/checks/batch_spread.py --runs runs_marks --method tacforesight --setting wiping --seed-base 300000 --trials 20 --out results/spread_ours --json results/spread_ours.json
echo LANE_S_DONE $(date)
