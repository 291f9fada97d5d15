#!/bin/bash
# lane T (repo2, work3 store): the camera DP+Tactile+Force on Swiping and Locking without the random crop
# (policy.vision.crop 1.0; the protocol's 0.9 shifts the image, and with it every keypoint, by up to 10 px in training),
# 3000 steps: the privileged bound finishes Swiping 20/20 where the camera policy finishes 1/20 — is the crop what blurs the aim?
export PYTHONPATH=/work/runs/repo2/src MUJOCO_GL=egl OMP_NUM_THREADS=1 MKL_NUM_THREADS=1
T="/work/main/.venv/bin/python -m tfs_cli"
cd /work/runs/exp
for t in swiping locking; do
  $T train policy --method dp_tf --task $t --data /work/runs/work3/data/store.h5 --out runs_nocrop/policy/dp_tf/$t --resume --device cpu --set policy.vision.crop=1.0 && echo TRAINED nocrop $t $(date)
  $T bench --methods dp_tf --tasks $t --trials 20 --seed-base 300000 --runs runs_nocrop --out results/nocrop/dp_tf-$t --workers 1
done
echo LANE_T_DONE $(date)
