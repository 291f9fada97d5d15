#!/bin/bash
# lane Q (repo2, vanishing marks): the Wiping-P policies (trained on Wiping's 150 demos + Wiping-P's 150 recovery demos)
# benched on nominal Wiping: can one policy per task serve both settings (5 trainings per method instead of 8)?
export PYTHONPATH=/work/runs/repo2/src MUJOCO_GL=egl OMP_NUM_THREADS=1 MKL_NUM_THREADS=1
T="/work/main/.venv/bin/python -m tfs_cli"
cd /work/runs/exp
for m in dp_tf tacforesight; do
  $T bench --methods $m --tasks wiping --trials 20 --seed-base 300000 --runs runs_shared --out results/shared/$m-wiping --workers 1
done
echo LANE_Q_DONE $(date)
