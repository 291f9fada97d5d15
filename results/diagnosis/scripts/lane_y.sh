#!/bin/bash
# lane Y (repo4): the batch-size spread of the baselines not yet measured (dp, kinedex, foar, rdp), on their
# first-edition Swiping checkpoints (/work/runs/work/runs: 3000 steps, trained small_cnn, the cpu recipe), 20 trials
# on the experiment seeds in batches of 10, 4, 1 and row-wise; waits for the log given first
export PYTHONPATH=/work/runs/repo4/src MUJOCO_GL=egl OMP_NUM_THREADS=1 MKL_NUM_THREADS=1
cd /work/runs/exp
while ! grep -q "_DONE" $1 2>/dev/null; do sleep 20; done
for m in dp kinedex foar rdp; do
  /work/main/.venv/bin/python /work/runs/repo4/benchmarks/checks/batch_spread.py --runs /work/runs/work/runs --method $m --setting swiping --seed-base 300000 --trials 20 --out results/spread_$m --json results/spread_$m.json
done
echo LANE_Y_DONE $(date)
