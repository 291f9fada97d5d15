#!/bin/bash
# lane D (after lane B): the batch-size spread of the camera DP+T+F and of the privileged bound on Wiping
while ! grep -q SPREAD_DONE /work/runs/exp/lane_b.log; do sleep 15; done
export PYTHONPATH=/work/runs/repo/src MUJOCO_GL=egl OMP_NUM_THREADS=1 MKL_NUM_THREADS=1
cd /work/runs/exp
PY=/work/main/.venv/bin/python
$PY /work/runs/repo/benchmarks/checks/batch_spread.py --runs runs_base --method dp_tf --setting wiping --seed-base 300000 \
  --trials 20 --out results/spread_cnn --json results/spread_cnn/dp_tf-wiping.json
echo SPREAD_CNN_DONE $(date)
$PY /work/runs/repo/benchmarks/checks/batch_spread.py --runs runs_base --method privileged --setting wiping --seed-base 300000 \
  --trials 20 --out results/spread_priv --json results/spread_priv/privileged-wiping.json
echo LANE_D_DONE $(date)
