#!/bin/bash
# lane G (repo2 = main fe2c62a): Wiping / Wiping-P with the wiped marks vanishing. Re-collect (seeds from 0, as before),
# the same store layout (same split); camera DP+T+F on Wiping-P then Wiping (chain 1, store.h5); a copy of the store
# for the frozen pose-located encoder (train vision, cache its features), DP+T+F on it (chain 2, store_frozen.h5)
export PYTHONPATH=/work/runs/repo2/src MUJOCO_GL=egl OMP_NUM_THREADS=1 MKL_NUM_THREADS=1
PY=/work/main/.venv/bin/python
T="$PY -m tfs_cli"
W=/work/runs/work3/data
cd /work/runs/work3
for t in wiping_p wiping; do $T collect --task $t --episodes 150 --out data/$t --workers 1 --resume --preset cpu || exit 1; done
[ -f data/store.h5 ] || $T convert data/adjustment data/adjustment_p data/insertion data/locking data/primitives data/swiping data/swiping_p data/wiping data/wiping_p --to store --out data/store.h5 --valid-ratio 0.1 || exit 1
echo STORE_DONE $(date)
cd /work/runs/exp
bench() { $T bench --methods $1 --tasks $2 --trials 20 --seed-base 300000 --runs $3 --out $4 --workers 1; }
(
  for s in wiping_p wiping; do
    $T train policy --method dp_tf --task $s --data $W/store.h5 --out runs_marks/policy/dp_tf/$s --resume --device cpu && echo TRAINED camera dp_tf $s $(date)
    bench dp_tf $s runs_marks results/marks/dp_tf-$s
  done
  echo CHAIN1_DONE $(date)
) > lane_g_chain1.log 2>&1 &
[ -f $W/store_frozen.h5 ] || (cp $W/store.h5 $W/store_frozen.h5.tmp && mv $W/store_frozen.h5.tmp $W/store_frozen.h5)
[ -f runs_pose/vision/pose/encoder.safetensors ] || $T train vision --data $W/store_frozen.h5 --out runs_pose/vision/pose --device cpu --resume \
   --set train_vision.pose_weight=1.0
echo VISION_DONE $(date)
ENC=runs_pose/vision/pose/encoder.safetensors
for s in wiping_p wiping; do
  $T train policy --method dp_tf --task $s --data $W/store_frozen.h5 --out runs_pose/policy/dp_tf/$s --resume --device cpu \
     --set policy.vision.name=spatial_ae --vision-weights $ENC && echo TRAINED pose-frozen dp_tf $s $(date)
  bench dp_tf $s runs_pose results/pose/dp_tf-$s
done
wait
echo LANE_G_DONE $(date)
