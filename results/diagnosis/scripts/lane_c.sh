#!/bin/bash
# lane C: the privileged bound (DP+T+F on true poses) on its own small stores (the shared store has readers, so
# nothing may write into it now), then the frozen-encoder DP+T+F on Wiping-P and Adjustment (shared store)
export PYTHONPATH=/work/runs/repo/src MUJOCO_GL=egl OMP_NUM_THREADS=1 MKL_NUM_THREADS=1
T="/work/main/.venv/bin/python -m tfs_cli"
cd /work/runs/exp
D=/work/runs/work/data
val() {
  local m=$1 s=$2 name=$3
  $T bench --methods $m --tasks $s --trials 20 --seed-base 300000 --runs runs_$name --out results/$name/$m-$s --workers 1 --resume 2>/dev/null || \
  $T bench --methods $m --tasks $s --trials 20 --seed-base 300000 --runs runs_$name --out results/$name/$m-$s --workers 1
}
while pgrep -f "variants.py runs_base/policy/privileged" > /dev/null; do sleep 10; done
if [ -d runs_base/policy/privileged ]; then
  mkdir -p runs_dponly/policy results/dponly
  mv runs_base/policy/privileged runs_dponly/policy/privileged; mv results/base/privileged-wiping results/dponly/ 2>/dev/null
  mv probe/privileged_wiping_variants.json probe/dponly_privileged_wiping_variants.json 2>/dev/null
fi
[ -f store_wiping.h5 ] || (cd /work/runs/work && $T convert data/wiping data/wiping_p --to store --out /work/runs/exp/store_wiping.h5 --valid-ratio 0.1)
(cd /work/runs/work && $T train policy --method privileged --task wiping --data /work/runs/exp/store_wiping.h5 --out /work/runs/exp/runs_base/policy/privileged/wiping --device cpu) && echo TRAINED privileged wiping $(date)
val privileged wiping base
/work/main/.venv/bin/python variants.py runs_base/policy/privileged/wiping wiping 20 probe/privileged_wiping_variants.json 4,2
(cd /work/runs/work && $T train policy --method privileged --task wiping_p --data /work/runs/exp/store_wiping.h5 --out /work/runs/exp/runs_base/policy/privileged/wiping_p --device cpu) && echo TRAINED privileged wiping_p $(date)
val privileged wiping_p base
val expert wiping_p base
echo LANE_C_PRIV_DONE $(date)
for s in wiping_p adjustment; do
  $T train policy --method dp_tf --task $s --data $D/store.h5 --out runs_frozen/policy/dp_tf/$s --resume --device cpu \
     --set policy.vision.name=spatial_ae --vision-weights runs_base/vision/default/encoder.safetensors && echo TRAINED dp_tf frozen $s $(date)
  val dp_tf $s frozen
done
echo LANE_C_DONE $(date)
