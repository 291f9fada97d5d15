#!/bin/bash
# lane P (repo = dcd6593, old store; Adjustment unchanged): the privileged bound on Adjustment at 10k steps with a
# state history of 8 frames (267 ms; the protocol's 2): does a memory of its own path let it continue the expert's search?
export PYTHONPATH=/work/runs/repo/src MUJOCO_GL=egl OMP_NUM_THREADS=1 MKL_NUM_THREADS=1
T="/work/main/.venv/bin/python -m tfs_cli"
cd /work/runs/exp
(cd /work/runs/work && $T train policy --method privileged --task adjustment --data /work/runs/exp/store_adjustment.h5 --out /work/runs/exp/runs_hist8/policy/privileged/adjustment --resume --device cpu --set train_policy.steps=10000 --set policy.state_history=8) && echo TRAINED privileged adjustment 10k hist8 $(date)
$T bench --methods privileged --tasks adjustment --trials 20 --seed-base 300000 --runs runs_hist8 --out results/hist8/privileged-adjustment --workers 1
echo LANE_P_DONE $(date)
