#!/bin/bash
# lane M1 (repo = dcd6593: the static-mark task; old store): TacForeSight on Wiping, training seed 1 (seed 0: runs_base)
export PYTHONPATH=/work/runs/repo/src MUJOCO_GL=egl OMP_NUM_THREADS=1 MKL_NUM_THREADS=1
T="/work/main/.venv/bin/python -m tfs_cli"
cd /work/runs/exp
mkdir -p runs_sseed1/wm && [ -d runs_sseed1/wm/default ] || cp -r runs_base/wm/default runs_sseed1/wm/
$T train policy --method tacforesight --task wiping --data /work/runs/work/data/store.h5 --wm runs_sseed1/wm/default --out runs_sseed1/policy/tacforesight/wiping --resume --device cpu --set train_policy.seed=1 && echo TRAINED ours static seed 1 $(date)
$T bench --methods tacforesight --tasks wiping --trials 20 --seed-base 300000 --runs runs_sseed1 --out results/sseed1/tacforesight-wiping --workers 1
echo LANE_M1_DONE $(date)
