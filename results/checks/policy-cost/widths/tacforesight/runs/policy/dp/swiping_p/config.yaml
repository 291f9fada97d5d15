model: dp
preset:
  policy:
    vision:
      name: small_cnn
      dim: 64
      widths:
      - 8
      - 16
      - 32
      - 64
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
  - swiping_p
  - swiping
  store: data/store.h5
  vision_weights: null
  stats:
    action_min:
    - -0.014188769273459911
    - -0.011092032305896282
    - -0.012710895389318466
    - -0.0054572634398937225
    - -0.009466028772294521
    - -0.08685498684644699
    - 0.0
    action_max:
    - 0.014706484042108059
    - 0.009976946748793125
    - 0.014227421022951603
    - 0.005842734128236771
    - 0.0027202845085412264
    - 0.08764541894197464
    - 0.0
    state_mean:
    - 0.44727620482444763
    - -0.014704437926411629
    - 0.14233054220676422
    - 0.9876322746276855
    - 0.016343409195542336
    - -0.0001804479252314195
    - 0.016343513503670692
    - -0.987632691860199
    - 2.2828300643595867e-05
    - 0.0005088098696433008
    - -0.025966107845306396
    - 0.22764219343662262
    - -0.00703171081840992
    - 0.8552888035774231
    - 0.0025512254796922207
    - 0.6280738115310669
    - -0.05159967020153999
    state_std:
    - 0.04461280629038811
    - 0.0411095917224884
    - 0.06952957063913345
    - 0.014542726799845695
    - 0.1566067785024643
    - 0.00154516298789531
    - 0.15660686790943146
    - 0.01454331073909998
    - 0.000688401807565242
    - 3.070995444431901e-05
    - 0.07137157022953033
    - 0.17278419435024261
    - 0.034824714064598083
    - 0.19155500829219818
    - 0.020388256758451462
    - 0.20503753423690796
    - 0.17769870162010193
    wrench_mean:
    - -0.3621181845664978
    - 0.02944272570312023
    - -0.41781848669052124
    - -0.006525279022753239
    - -0.07075624167919159
    - -0.00025877743610180914
    wrench_std:
    - 0.6700082421302795
    - 0.28508689999580383
    - 0.6931782960891724
    - 0.06286123394966125
    - 0.13115821778774261
    - 0.008368941023945808
  episodes:
    train: 267
    valid: 33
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
