model: tacforesight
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
  store: /work/runs/work3/data/store.h5
  vision_weights: null
  latents: features/wm/wm-default
  latents_file: runs_steps10k/wm/default/latents.h5
  latent_dim: 128
  wm_horizon: 8
  wm: runs_steps10k/wm/default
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
    - 0.4509642720222473
    - 0.02456332929432392
    - 0.12088929861783981
    - 0.990937352180481
    - -0.019887372851371765
    - 4.184067074675113e-05
    - -0.019887609407305717
    - -0.9909371137619019
    - -1.6310817954945378e-05
    - 0.01489013247191906
    - 0.045140497386455536
    - 0.30232712626457214
    - 0.01188938319683075
    - 0.8830723166465759
    - -0.0033055401872843504
    - 0.5812549591064453
    - 0.08001627773046494
    state_std:
    - 0.034952983260154724
    - 0.09243767708539963
    - 0.05715887248516083
    - 0.0154113145545125
    - 0.13343031704425812
    - 0.001974362414330244
    - 0.13343040645122528
    - 0.015411731787025928
    - 0.0008252128027379513
    - 0.016109401360154152
    - 0.16281259059906006
    - 0.13706882297992706
    - 0.05033120512962341
    - 0.14151433110237122
    - 0.030502330511808395
    - 0.1661062240600586
    - 0.24371126294136047
    wrench_mean:
    - 0.06694024056196213
    - -0.002394838724285364
    - -0.13385696709156036
    - 0.0006118168821558356
    - 0.016565030440688133
    - 0.0002128263731719926
    wrench_std:
    - 1.8028546571731567
    - 0.380566269159317
    - 0.7033442258834839
    - 0.09476364403963089
    - 0.4464821517467499
    - 0.004668053705245256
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
