#!/bin/bash
# lane U (repo2, work3 store): camera DP+Tactile+Force on Wiping-P at the new protocol's steps (min_epochs 3.5 over its
# 109,285 training frames = ceil(3.5 * 109285 / 64) = 5977 steps; repo2 predates the key, so the steps are given)
export PYTHONPATH=/work/runs/repo2/src MUJOCO_GL=egl OMP_NUM_THREADS=1 MKL_NUM_THREADS=1
T="/work/main/.venv/bin/python -m tfs_cli"
cd /work/runs/exp
$T train policy --method dp_tf --task wiping_p --data /work/runs/work3/data/store.h5 --out runs_protocol/policy/dp_tf/wiping_p --resume --device cpu --set train_policy.steps=5977 && echo TRAINED dp_tf wiping_p 5977 $(date)
$T bench --methods dp_tf --tasks wiping_p --trials 20 --seed-base 300000 --runs runs_protocol --out results/protocol/dp_tf-wiping_p --workers 1
echo LANE_U_DONE $(date)
