#!/bin/bash
# lane L1 (repo2, work3 store): TacForeSight on Wiping (vanishing marks), training seed 1 (seed 0: runs_marks)
export PYTHONPATH=/work/runs/repo2/src MUJOCO_GL=egl OMP_NUM_THREADS=1 MKL_NUM_THREADS=1
T="/work/main/.venv/bin/python -m tfs_cli"
cd /work/runs/exp
mkdir -p runs_oseed1/wm && cp -r runs_marks/wm/default runs_oseed1/wm/ 2>/dev/null
$T train policy --method tacforesight --task wiping --data /work/runs/work3/data/store.h5 --wm runs_oseed1/wm/default --out runs_oseed1/policy/tacforesight/wiping --resume --device cpu --set train_policy.seed=1 && echo TRAINED ours seed 1 $(date)
$T bench --methods tacforesight --tasks wiping --trials 20 --seed-base 300000 --runs runs_oseed1 --out results/oseed1/tacforesight-wiping --workers 1
echo LANE_L1_DONE $(date)
