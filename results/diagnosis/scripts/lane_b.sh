#!/bin/bash
# lane B (one core): the privileged upper bound and DP+Tactile+Force (trained camera CNN / frozen in-domain
# encoder) on wiping, each benched on experiment seeds 300000+ (disjoint from demos 0+ and the bench's 100000+)
export PYTHONPATH=/work/runs/repo/src MUJOCO_GL=egl OMP_NUM_THREADS=1 MKL_NUM_THREADS=1
T="/work/main/.venv/bin/python -m tfs_cli"
cd /work/runs/exp
STORE=/work/runs/work/data/store.h5
val() {  # method setting runs-name [--set ...]
  local m=$1 s=$2 name=$3; shift 3
  $T bench --methods $m --tasks $s --trials 20 --seed-base 300000 --runs runs_$name --out results/$name/$m-$s --workers 1 "$@" --resume 2>/dev/null || \
  $T bench --methods $m --tasks $s --trials 20 --seed-base 300000 --runs runs_$name --out results/$name/$m-$s --workers 1 "$@"
}
[ -f runs_base/vision/default/encoder.safetensors ] || $T train vision --data $STORE --out runs_base/vision/default --device cpu --resume
echo VISION_DONE $(date)
$T train policy --method privileged --task wiping --data $STORE --out runs_base/policy/privileged/wiping --resume --device cpu && echo TRAINED privileged $(date)
val privileged wiping base
val expert wiping base
$T train policy --method dp_tf --task wiping --data $STORE --out runs_frozen/policy/dp_tf/wiping --resume --device cpu \
   --set policy.vision.name=spatial_ae --vision-weights runs_base/vision/default/encoder.safetensors && echo TRAINED dp_tf frozen $(date)
val dp_tf wiping frozen
$T train policy --method dp_tf --task wiping --data $STORE --out runs_base/policy/dp_tf/wiping --resume --device cpu && echo TRAINED dp_tf $(date)
val dp_tf wiping base
echo LANE_B_DONE $(date)
# how far the frozen-encoder DP+T+F's outcomes move with the batch size

/work/main/.venv/bin/python /work/runs/repo/benchmarks/checks/batch_spread.py --runs runs_frozen --method dp_tf --setting wiping \
  --seed-base 300000 --trials 20 --out results/spread --json results/spread/dp_tf-wiping.json
echo SPREAD_DONE $(date)
