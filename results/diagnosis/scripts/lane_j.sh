#!/bin/bash
# lane J (repo2, work3 store: vanishing marks): camera DP+T+F on Wiping, training seeds 1 and 2 (seed 0 is runs_marks)
export PYTHONPATH=/work/runs/repo2/src MUJOCO_GL=egl OMP_NUM_THREADS=1 MKL_NUM_THREADS=1
T="/work/main/.venv/bin/python -m tfs_cli"
cd /work/runs/exp
for seed in 1 2; do
  $T train policy --method dp_tf --task wiping --data /work/runs/work3/data/store.h5 --out runs_seed$seed/policy/dp_tf/wiping --resume --device cpu --set train_policy.seed=$seed && echo TRAINED seed $seed $(date)
  $T bench --methods dp_tf --tasks wiping --trials 20 --seed-base 300000 --runs runs_seed$seed --out results/seed$seed/dp_tf-wiping --workers 1
done
echo LANE_J_DONE $(date)
