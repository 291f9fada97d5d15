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
    state_history: 8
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
    steps: 10000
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
  - adjustment
  store: /work/runs/exp/store_adjustment.h5
  vision_weights: null
  stats:
    action_min:
    - -0.013287113979458809
    - -0.011795216239988804
    - -0.014357657171785831
    - -0.0068053281866014
    - -0.00897342711687088
    - -0.10145246982574463
    - 0.0
    action_max:
    - 0.013243398629128933
    - 0.0077172620221972466
    - 0.014610842801630497
    - 0.009799838066101074
    - 0.007063411176204681
    - 0.10224447399377823
    - 0.08500000089406967
    state_mean:
    - 0.4503254294395447
    - 0.024198908358812332
    - 0.1210247278213501
    - 0.99025958776474
    - -0.014298997819423676
    - 3.089856909355149e-05
    - -0.014299239963293076
    - -0.9902592897415161
    - -1.0068147275887895e-05
    - 0.014892497099936008
    - 0.04357977211475372
    - 0.30051979422569275
    - 0.013142138719558716
    - 0.8809533715248108
    - -0.003971367608755827
    - 0.5809688568115234
    - 0.0745478942990303
    state_std:
    - 0.03553459048271179
    - 0.0926332101225853
    - 0.057296160608530045
    - 0.0164497047662735
    - 0.1386205554008484
    - 0.0019731074571609497
    - 0.13862061500549316
    - 0.016450174152851105
    - 0.0008429799345321953
    - 0.01610628142952919
    - 0.1641463041305542
    - 0.13882043957710266
    - 0.05019291490316391
    - 0.14414775371551514
    - 0.030317211523652077
    - 0.16685861349105835
    - 0.2511088252067566
    wrench_mean:
    - 0.05507327988743782
    - 0.004211761988699436
    - -0.13049568235874176
    - -0.0010200839024037123
    - 0.013532312586903572
    - 0.0002504970761947334
    wrench_std:
    - 1.801896333694458
    - 0.3823476731777191
    - 0.6990182995796204
    - 0.09510739147663116
    - 0.4462275803089142
    - 0.00483532901853323
  episodes:
    train: 137
    valid: 13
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
