#!/bin/bash
# lane M2 (repo = dcd6593: the static-mark task; old store): TacForeSight on Wiping, training seed 2 (seed 0: runs_base)
export PYTHONPATH=/work/runs/repo/src MUJOCO_GL=egl OMP_NUM_THREADS=1 MKL_NUM_THREADS=1
T="/work/main/.venv/bin/python -m tfs_cli"
cd /work/runs/exp
mkdir -p runs_sseed2/wm && [ -d runs_sseed2/wm/default ] || cp -r runs_base/wm/default runs_sseed2/wm/
$T train policy --method tacforesight --task wiping --data /work/runs/work/data/store.h5 --wm runs_sseed2/wm/default --out runs_sseed2/policy/tacforesight/wiping --resume --device cpu --set train_policy.seed=2 && echo TRAINED ours static seed 2 $(date)
$T bench --methods tacforesight --tasks wiping --trials 20 --seed-base 300000 --runs runs_sseed2 --out results/sseed2/tacforesight-wiping --workers 1
echo LANE_M2_DONE $(date)
