#!/usr/bin/env bash
# The narrow small_cnn alone (8-16-32-64) at 3000 steps, on the two cells the bundle lowered most.
set -euo pipefail
W=/work/runs/s23x; cd $W/widths
export PYTHONPATH=$W/repo/src OMP_NUM_THREADS=1 MUJOCO_GL=egl
TFS="/work/main/.venv/bin/python -m tfs_cli"
echo "$(date -u +%H:%M:%S) widths start" >> $W/stages.log
$TFS train policy --method tacforesight --task insertion --data data/store.h5 --out runs/policy/tacforesight/insertion --set train_policy.steps=3000 > $W/widths.tfs.log 2>&1 &
$TFS train policy --method dp --task swiping_p --data data/store.h5 --out runs/policy/dp/swiping_p --set train_policy.steps=3000 > $W/widths.dp.log 2>&1 &
wait
echo "$(date -u +%H:%M:%S) widths trained" >> $W/stages.log
$TFS bench --methods tacforesight --tasks insertion --trials 20 --out results --workers 1 > $W/widths.bench1.log 2>&1 &
$TFS bench --methods dp --tasks swiping_p --trials 20 --out results_dp --workers 1 > $W/widths.bench2.log 2>&1 &
wait
echo "$(date -u +%H:%M:%S) widths benched" >> $W/stages.log
