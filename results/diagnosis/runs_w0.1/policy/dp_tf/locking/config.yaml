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
      pose_weight: 0.1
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
  - locking
  store: /work/runs/work3/data/store.h5
  vision_weights: null
  stats:
    action_min:
    - -0.007079831790179014
    - -0.00538242282345891
    - -0.012210249900817871
    - -0.006977630779147148
    - -0.009433114901185036
    - -0.05906376615166664
    - 0.0
    action_max:
    - 0.0024668865371495485
    - 0.005019115284085274
    - 0.016419943422079086
    - 0.008351758122444153
    - 0.003647229867056012
    - 0.08631648868322372
    - 0.08500000089406967
    state_mean:
    - 0.44426295161247253
    - -0.0008980154525488615
    - 0.127360001206398
    - 0.7325242161750793
    - 0.2471817433834076
    - -6.694058538414538e-05
    - 0.247182235121727
    - -0.7325246334075928
    - 0.0002354272291995585
    - 0.024669352918863297
    - -0.07886917144060135
    - 0.26881226897239685
    - 0.07072987407445908
    - 0.843511700630188
    - -0.061399415135383606
    - 0.5821661949157715
    - -0.3407520353794098
    state_std:
    - 0.033667728304862976
    - 0.0502665638923645
    - 0.07420402020215988
    - 0.4106951951980591
    - 0.48337969183921814
    - 0.0018424495356157422
    - 0.48338037729263306
    - 0.41069602966308594
    - 0.001246941857971251
    - 0.02377956546843052
    - 0.17018595337867737
    - 0.14863088726997375
    - 0.13493964076042175
    - 0.15332618355751038
    - 0.11620128899812698
    - 0.22154004871845245
    - 0.652913510799408
    wrench_mean:
    - -0.0054998015984892845
    - 0.020430078729987144
    - -0.04786659777164459
    - -0.004417350981384516
    - -0.0008987865294329822
    - 0.0008332979050464928
    wrench_std:
    - 0.09511867165565491
    - 0.11396534740924835
    - 0.8702587485313416
    - 0.02649291791021824
    - 0.02140701375901699
    - 0.02418980374932289
  episodes:
    train: 133
    valid: 17
    train_frames: 50241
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
