model: rdp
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
  - adjustment_p
  - adjustment
  store: data/store.h5
  vision_weights: null
  stats:
    action_min:
    - -0.013287113979458809
    - -0.011795216239988804
    - -0.014357657171785831
    - -0.007402158807963133
    - -0.00897342711687088
    - -0.10145246982574463
    - 0.0
    action_max:
    - 0.01348405797034502
    - 0.00881647877395153
    - 0.015259984880685806
    - 0.009799838066101074
    - 0.007171462289988995
    - 0.10295404493808746
    - 0.08500000089406967
    state_mean:
    - 0.45034459233283997
    - 0.02934383600950241
    - 0.11924498528242111
    - 0.9911922216415405
    - -0.016285037621855736
    - 2.5321589419036172e-05
    - -0.01628529280424118
    - -0.9911920428276062
    - -1.7074906281777658e-05
    - 0.014795451425015926
    - 0.053621746599674225
    - 0.3055153787136078
    - 0.01394575648009777
    - 0.8816739916801453
    - -0.004922826308757067
    - 0.5766756534576416
    - 0.0881848931312561
    state_std:
    - 0.036527637392282486
    - 0.09260067343711853
    - 0.056733179837465286
    - 0.01554493885487318
    - 0.130936861038208
    - 0.0018617277964949608
    - 0.13093693554401398
    - 0.015545518137514591
    - 0.0008448557928204536
    - 0.015807854011654854
    - 0.16427883505821228
    - 0.1387762427330017
    - 0.04954347759485245
    - 0.14657680690288544
    - 0.030080968514084816
    - 0.16577212512493134
    - 0.24541328847408295
    wrench_mean:
    - 0.04820684716105461
    - -0.004128753207623959
    - -0.07957559078931808
    - 0.0010313830571249127
    - 0.011941465549170971
    - 0.0003578143659979105
    wrench_std:
    - 1.6835720539093018
    - 0.47346383333206177
    - 0.6822202205657959
    - 0.1177268847823143
    - 0.4150775969028473
    - 0.0094351377338171
  episodes:
    train: 275
    valid: 25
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
