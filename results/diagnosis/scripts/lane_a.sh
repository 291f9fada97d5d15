#!/bin/bash
# lane A (one core): the wrench world model, then TacForeSight on wiping
export PYTHONPATH=/work/runs/repo/src MUJOCO_GL=egl OMP_NUM_THREADS=1 MKL_NUM_THREADS=1
T="/work/main/.venv/bin/python -m tfs_cli"
cd /work/runs/exp
STORE=/work/runs/work/data/store.h5
$T train wm --data $STORE --out runs_base/wm/default --resume --device cpu && echo WM_DONE
$T train policy --method tacforesight --task wiping --data $STORE --wm runs_base/wm/default --out runs_base/policy/tacforesight/wiping --resume --device cpu && echo OURS_WIPING_DONE
$T bench --methods tacforesight --tasks wiping --trials 20 --seed-base 300000 --runs runs_base --out results/base/tacforesight-wiping --workers 1
echo LANE_A_DONE $(date)
