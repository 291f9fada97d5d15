model: spatial_ae
preset:
  policy:
    vision:
      name: spatial_ae
      dim: 64
      widths:
      - 16
      - 32
      - 64
      - 128
      pool: spatial_softmax
      keypoints: 32
      crop: 0.9
      image_size: 224
  train_vision:
    steps: 3000
    batch: 64
    lr: 0.001
    warmup: 100
    weight_decay: 0.0
    clip: 1.0
    val_every: 500
    frames: 40000
    val_frames: 2000
    decoder_side: 24
    reconstruction_weight: 1.0
    pose_weight: 1.0
    seed: 0
meta:
  store: /work/runs/work3/data/store_frozen.h5
  frames: 40000
  valid_frames: 2000
