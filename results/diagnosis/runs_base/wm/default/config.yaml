model: tacforcewm
condition: wrench
state_dim: 17
wm:
  dim: 128
  horizon: 8
  offset: 8
  tokenizer:
    channels: 8
    levels: 3
    layers: 2
    heads: 4
  force:
    channels: 64
    dilations:
    - 1
    - 2
    - 4
    - 8
  predictor:
    layers: 3
    heads: 4
train:
  steps: 3000
  batch: 32
  lr: 0.0003
  warmup: 200
  weight_decay: 0.05
  clip: 1.0
  lambda_dyn: 1.0
  lambda_sig: 0.09
  slices: 256
  val_every: 250
  val_batches: 8
  memory_gb: 8.0
  seed: 0
store: /work/runs/work/data/store.h5
