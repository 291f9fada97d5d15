#!/bin/bash
# lane R (repo = dcd6593, old store with the privileged poses; Swiping and Locking data unchanged by the marks): the
# privileged bound (true poses + touch + force) on Swiping and Locking, 3000 steps: perception or control?
export PYTHONPATH=/work/runs/repo/src MUJOCO_GL=egl OMP_NUM_THREADS=1 MKL_NUM_THREADS=1
T="/work/main/.venv/bin/python -m tfs_cli"
cd /work/runs/exp
for t in swiping locking; do
  (cd /work/runs/work && $T train policy --method privileged --task $t --data /work/runs/work/data/store.h5 --out /work/runs/exp/runs_base/policy/privileged/$t --resume --device cpu) && echo TRAINED privileged $t $(date)
  $T bench --methods privileged --tasks $t --trials 20 --seed-base 300000 --runs runs_base --out results/base/privileged-$t --workers 1
done
echo LANE_R_DONE $(date)
