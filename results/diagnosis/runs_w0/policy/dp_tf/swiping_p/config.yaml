model: dp_tf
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
      pose_weight: 0.0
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
    steps: 5169
    min_epochs: 3.5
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
  - swiping_p
  - swiping
  store: /work/runs/work3/data/store.h5
  vision_weights: null
  stats:
    action_min:
    - -0.014196419157087803
    - -0.011092032305896282
    - -0.012710895389318466
    - -0.0054572634398937225
    - -0.009466028772294521
    - -0.08685498684644699
    - 0.0
    action_max:
    - 0.014854143373668194
    - 0.009277727454900742
    - 0.014227421022951603
    - 0.005842734128236771
    - 0.0027202845085412264
    - 0.08764541894197464
    - 0.0
    state_mean:
    - 0.4476073384284973
    - -0.018250109627842903
    - 0.14223945140838623
    - 0.9877825975418091
    - 0.02217116393148899
    - -0.00018058995192404836
    - 0.022171271964907646
    - -0.9877830743789673
    - 2.3970840629772283e-05
    - 0.0005084033473394811
    - -0.032470691949129105
    - 0.22917960584163666
    - -0.008465379476547241
    - 0.8572858572006226
    - 0.0029737851582467556
    - 0.6285379528999329
    - -0.06576278060674667
    state_std:
    - 0.0447726771235466
    - 0.041916195303201675
    - 0.069539874792099
    - 0.0145188607275486
    - 0.15475960075855255
    - 0.0015474780229851604
    - 0.1547597050666809
    - 0.01451943814754486
    - 0.0006785895093344152
    - 3.0785577109782025e-05
    - 0.07349947094917297
    - 0.17329248785972595
    - 0.03472333028912544
    - 0.19195114076137543
    - 0.02017858996987343
    - 0.20479516685009003
    - 0.17927461862564087
    wrench_mean:
    - -0.35689735412597656
    - 0.02843521349132061
    - -0.4211595356464386
    - -0.006310705561190844
    - -0.06972991675138474
    - -0.00030758758657611907
    wrench_std:
    - 0.678843080997467
    - 0.28783735632896423
    - 0.6936872005462646
    - 0.06344488263130188
    - 0.13281689584255219
    - 0.008228540420532227
  episodes:
    train: 268
    valid: 32
    train_frames: 94509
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
