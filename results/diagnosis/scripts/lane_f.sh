#!/bin/bash
# lane F (one core): Adjustment and Adjustment-P — expert, privileged bound (own small store), camera DP+T+F
export PYTHONPATH=/work/runs/repo/src MUJOCO_GL=egl OMP_NUM_THREADS=1 MKL_NUM_THREADS=1
T="/work/main/.venv/bin/python -m tfs_cli"
cd /work/runs/exp
D=/work/runs/work/data
val() {
  local m=$1 s=$2 name=$3
  $T bench --methods $m --tasks $s --trials 20 --seed-base 300000 --runs runs_$name --out results/$name/$m-$s --workers 1 --resume 2>/dev/null || \
  $T bench --methods $m --tasks $s --trials 20 --seed-base 300000 --runs runs_$name --out results/$name/$m-$s --workers 1
}
[ -f store_adjustment.h5 ] || (cd /work/runs/work && $T convert data/adjustment data/adjustment_p --to store --out /work/runs/exp/store_adjustment.h5 --valid-ratio 0.1)
val expert adjustment base
(cd /work/runs/work && $T train policy --method privileged --task adjustment --data /work/runs/exp/store_adjustment.h5 --out /work/runs/exp/runs_base/policy/privileged/adjustment --resume --device cpu) && echo TRAINED privileged adjustment $(date)
val privileged adjustment base
$T train policy --method dp_tf --task adjustment --data $D/store.h5 --out runs_base/policy/dp_tf/adjustment --resume --device cpu && echo TRAINED dp_tf adjustment $(date)
val dp_tf adjustment base
val expert adjustment_p base
(cd /work/runs/work && $T train policy --method privileged --task adjustment_p --data /work/runs/exp/store_adjustment.h5 --out /work/runs/exp/runs_base/policy/privileged/adjustment_p --resume --device cpu) && echo TRAINED privileged adjustment_p $(date)
val privileged adjustment_p base
echo LANE_F_DONE $(date)
