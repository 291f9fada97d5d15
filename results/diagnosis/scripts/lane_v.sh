#!/bin/bash
# lane V (repo3 = main 0630679, work3 store): camera DP+Tactile+Force at the cpu protocol (3000 steps) on Swiping then Locking,
# the baselines of the auxiliary pose-loss check
export PYTHONPATH=/work/runs/repo3/src MUJOCO_GL=egl OMP_NUM_THREADS=1 MKL_NUM_THREADS=1
T="/work/main/.venv/bin/python -m tfs_cli"
cd /work/runs/exp
task=$1
$T train policy --method dp_tf --task $task --data /work/runs/work3/data/store.h5 --out runs_v0/policy/dp_tf/$task --resume --device cpu && echo TRAINED dp_tf $task $(date)
$T bench --methods dp_tf --tasks $task --trials 20 --seed-base 300000 --runs runs_v0 --out results/v0/dp_tf-$task --workers 1
echo LANE_V_DONE $task $(date)
