#!/bin/bash
# lane K (repo2, work3 store): TacForeSight on nominal Wiping with the vanishing marks; then the 3000-step snapshot of the
# 10k camera DP+T+F on Adjustment (lane H2), when it exists
export PYTHONPATH=/work/runs/repo2/src MUJOCO_GL=egl OMP_NUM_THREADS=1 MKL_NUM_THREADS=1
T="/work/main/.venv/bin/python -m tfs_cli"
cd /work/runs/exp
$T train policy --method tacforesight --task wiping --data /work/runs/work3/data/store.h5 --wm runs_marks/wm/default --out runs_marks/policy/tacforesight/wiping --resume --device cpu && echo TRAINED ours wiping $(date)
$T bench --methods tacforesight --tasks wiping --trials 20 --seed-base 300000 --runs runs_marks --out results/marks/tacforesight-wiping --workers 1
export PYTHONPATH=/work/runs/repo/src
while [ ! -d runs_snap3000/policy/dp_tf/adjustment ]; do sleep 20; done
$T bench --methods dp_tf --tasks adjustment --trials 20 --seed-base 300000 --runs runs_snap3000 --out results/snap3000/dp_tf-adjustment --workers 1
echo LANE_K_DONE $(date)
