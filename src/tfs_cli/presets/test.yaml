# Seconds-scale runs for the test suite; the physics and sensors are the default ones.
base: cpu
render:
  width: 320
  height: 240
wm:
  dim: 32
  horizon: 4
  offset: 2
  tokenizer:
    channels: 8
    levels: 2
    layers: 1
    heads: 2
  force:
    channels: 16
    dilations: [1, 2]
  predictor:
    layers: 1
    heads: 2
train_wm:
  steps: 150
  batch: 16
  lr: 0.002
  warmup: 10
  slices: 64
  val_every: 50
  val_batches: 2
