model: privileged
preset:
  policy:
    vision:
      name: small_cnn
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
    obs_steps: 1
    state_history: 2
    horizon: 16
    action_frame: step
    execute: 8
    width: 128
    heads: 4
    cond_dim: 256
    unet:
      down_dims:
      - 64
      - 128
      kernel: 5
      step_embed: 64
    flow_steps: 10
    time_law: beta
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
  train_policy:
    steps: 3000
    batch: 64
    lr: 0.0003
    warmup: 200
    weight_decay: 1.0e-06
    clip: 1.0
    ema: 0.999
    val_every: 500
    val_batches: 4
    memory_gb: 8.0
    seed: 0
  baselines:
    dp:
      train_steps: 100
      prediction: sample
      inference_steps: 10
      tactile_channels: 8
      tactile_levels: 3
      tactile_layers: 1
      tactile_width: 64
      force_channels: 32
      force_dilations:
      - 1
      - 2
      - 4
      - 8
    foar:
      future_frames: 8
      force_threshold: 1.0
      torque_threshold: 0.2
      bce_weight: 0.1
      shift: 0.003
    kinedex:
      train_steps: 100
      prediction: epsilon
      inference_steps: 10
      tactile_channels: 8
      tactile_levels: 3
      tactile_layers: 1
      tactile_width: 64
      force_weight: 0.1
      force_gain: 0.3
      force_limit: 0.01
      stiffness: 600.0
    rdp:
      train_steps: 100
      prediction: epsilon
      inference_steps: 10
      feedback: wrench
      pca_dims: 15
      downsample: 4
      latent_channels: 4
      encoder_channels: 64
      decoder_hidden: 64
      kl_weight: 0.0001
      latent_weight: 1.0
meta:
  tasks:
  - wiping_p
  - wiping
  store: /work/runs/exp/store_wiping.h5
  vision_weights: null
  stats:
    action_min:
    - -0.01433083787560463
    - -0.020928995683789253
    - -0.020108450204133987
    - -0.1070692390203476
    - -0.00814727507531643
    - -0.008200189098715782
    - 0.0
    action_max:
    - 0.011333918198943138
    - 0.01990276202559471
    - 0.03146558254957199
    - 0.07079031318426132
    - 0.004683502949774265
    - 0.004604042507708073
    - 0.0
    state_mean:
    - 0.45276278257369995
    - 0.040199924260377884
    - 0.2751658856868744
    - 0.9999999403953552
    - 6.437319098040462e-05
    - 0.0004073506861459464
    - 0.00011508571333251894
    - -0.9019214510917664
    - 0.19268497824668884
    - 0.015467782504856586
    - 0.14546656608581543
    - 0.14549721777439117
    - 0.042301859706640244
    - 1.1606149673461914
    - -0.1886408030986786
    - 1.2230762243270874
    - 0.2622087001800537
    state_std:
    - 0.039762381464242935
    - 0.0825589969754219
    - 0.03453470394015312
    - 7.127873232093407e-06
    - 0.0010342863388359547
    - 0.002014205791056156
    - 0.0007634845096617937
    - 0.06196492165327072
    - 0.3822140693664551
    - 2.4351624233531766e-05
    - 0.27555572986602783
    - 0.17290620505809784
    - 0.11303776502609253
    - 0.19895178079605103
    - 0.38728246092796326
    - 0.14755858480930328
    - 0.5162714719772339
    wrench_mean:
    - -0.004397211596369743
    - -1.2339850664138794
    - -2.1318185329437256
    - 0.29188016057014465
    - 0.009859391488134861
    - -0.004342035390436649
    wrench_std:
    - 0.3748893439769745
    - 2.656301498413086
    - 3.2920565605163574
    - 0.6353983283042908
    - 0.08821872621774673
    - 0.012601954862475395
  episodes:
    train: 270
    valid: 30
sim:
  rates:
    physics_hz: 600
    wrench_hz: 120
    frame_hz: 30
  controller:
    stiffness_pos: 600.0
    stiffness_rot: 60.0
    damping_ratio: 1.0
    nullspace_stiffness: 20.0
    nullspace_damping: 2.0
    model_update_hz: 60
    home:
    - 0.0
    - -0.247
    - 0.0
    - 0.909
    - 0.0
    - 1.156
    - 0.0
  gripper:
    force_limit: 60.0
  camera:
    width: 96
    height: 96
    fovy: 58.0
  wrench:
    force_noise: 0.03
    torque_noise: 0.002
  tactile:
    normal_compliance: 10.0
    lateral_gain: 0.15
    shear_compliance: 30.0
    friction: 1.0
    spread: 1.0
    time_constant: 0.05
    latency_frames: 1
    noise: 0.003
