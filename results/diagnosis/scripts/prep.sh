#!/bin/bash
# after convert, before any reader holds the store: everything that writes into it (the frozen encoder's
# features, the privileged poses); then the two lanes read it side by side
export PYTHONPATH=/work/runs/repo/src MUJOCO_GL=egl OMP_NUM_THREADS=2 MKL_NUM_THREADS=2
PY=/work/main/.venv/bin/python
cd /work/runs/exp
STORE=/work/runs/work/data/store.h5
W=runs_base/vision/default/encoder.safetensors
[ -f $W ] || $PY -m tfs_cli train vision --data $STORE --out runs_base/vision/default --device cpu --resume
echo VISION_TRAINED $(date)
$PY - <<PYEOF
import time
from pathlib import Path
from tfs_cli.config import load_preset
from tfs_cli.nets.vision import make_vision_encoder
from tfs_cli.train.features import POSES_KEY, cache_object_poses, has_features
from tfs_cli.train.vision import cache_encoder_features, encoder_key
store, weights = Path("$STORE"), Path("$W")
t = time.time()
if not has_features(store, POSES_KEY.removeprefix("features/")):
    cache_object_poses(store)
print("poses cached", round(time.time() - t, 1), "s", flush=True)
t = time.time()
key = encoder_key(weights)
if not has_features(store, key.removeprefix("features/")):
    encoder = make_vision_encoder({**load_preset("cpu")["policy"]["vision"], "name": "spatial_ae"}, weights)
    cache_encoder_features(store, encoder, key)
print("encoder features cached", key, round(time.time() - t, 1), "s", flush=True)
PYEOF
echo PREP_DONE $(date)
nohup ./lane_a.sh > lane_a.log 2>&1 &
nohup ./lane_b.sh > lane_b.log 2>&1 &
