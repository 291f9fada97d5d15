#!/bin/bash
# lane H (repo = main dcd6593, old store; Adjustment is unchanged by the marks): the privileged bound on Adjustment at
# 10k steps (3k scored 22.5%, 0/20, val error still falling), then its executed horizon 4 and 2
export PYTHONPATH=/work/runs/repo/src MUJOCO_GL=egl OMP_NUM_THREADS=1 MKL_NUM_THREADS=1
T="/work/main/.venv/bin/python -m tfs_cli"
cd /work/runs/exp
(cd /work/runs/work && $T train policy --method privileged --task adjustment --data /work/runs/exp/store_adjustment.h5 --out /work/runs/exp/runs_steps10k/policy/privileged/adjustment --resume --device cpu --set train_policy.steps=10000) && echo TRAINED privileged adjustment 10k $(date)
$T bench --methods privileged --tasks adjustment --trials 20 --seed-base 300000 --runs runs_steps10k --out results/steps10k/privileged-adjustment --workers 1
echo LANE_H_DONE $(date)
