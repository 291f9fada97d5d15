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
policy:
  vision:
    dim: 16
    widths: [8, 16, 32, 64]
    pose_weight: 0.0       # no pose probe: the tests that want it say so
  horizon: 8
  execute: 4
  width: 32
  heads: 2
  cond_dim: 64
  unet:
    down_dims: [32, 64]
    step_embed: 16
train_policy:
  steps: 200
  min_epochs: 0.0          # the steps alone (cpu's floor would train the tests' few demos for hundreds of steps)
  batch: 32
  lr: 0.002
  warmup: 10
  ema: 0.9
  val_every: 100
  val_batches: 2
train_vision:
  steps: 60
  batch: 16
  warmup: 5
  val_every: 30
  frames: 400
  val_frames: 64
  decoder_side: 12
bench:
  trials: 2
  batch: 2
