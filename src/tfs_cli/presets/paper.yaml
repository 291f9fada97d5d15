# The paper's platform sizes (GPU machines). The wrist camera keeps the 96 x 96 default of
# the policy's input unless a run overrides it.
base: cpu
render:
  width: 1280
  height: 960
wm:                        # 11.8M parameters, as in the paper
  dim: 256
  horizon: 8
  offset: 8
  tokenizer:
    channels: 64
    levels: 2
    layers: 4
    heads: 8
  force:
    channels: 128
    dilations: [1, 2, 4, 8, 16]
  predictor:
    layers: 6
    heads: 8
train_wm:
  steps: 150000
  batch: 64
policy:                    # 68.9M parameters with the frozen DINOv2-small (22.1M), as in the paper
  vision:
    name: dinov2_small
    pose_weight: 0.0       # the frozen DINOv2 has no camera weights for the pose probe to train
  width: 512
  heads: 8
  cond_dim: 672
  unet:
    down_dims: [192, 384, 768]
    step_embed: 128
  time_law: uniform        # the paper draws the flow time τ ~ U(0, 1) (cpu.yaml: beta)
train_policy:
  steps: 60000
  batch: 128
  lr: 0.0001
  warmup: 500
  ema: 0.9999
  val_every: 2000
  val_batches: 8
