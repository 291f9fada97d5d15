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
  - wiping
  store: /work/runs/exp/store_wiping.h5
  vision_weights: null
  stats:
    action_min:
    - -0.014262289740145206
    - -0.02025996334850788
    - -0.01730482466518879
    - -0.1070636585354805
    - -0.00814727507531643
    - -0.007416219916194677
    - 0.0
    action_max:
    - 0.011061195284128189
    - 0.019359702244400978
    - 0.011750894598662853
    - 0.07079031318426132
    - 0.004664478357881308
    - 0.004551537334918976
    - 0.0
    state_mean:
    - 0.45127764344215393
    - 0.04262004420161247
    - 0.27323102951049805
    - 0.9999999403953552
    - 8.258598973043263e-05
    - 0.00034337068791501224
    - 0.00012947306095156819
    - -0.8983505368232727
    - 0.2134745717048645
    - 0.01544272992759943
    - 0.1572837382555008
    - 0.14796209335327148
    - 0.04750148206949234
    - 1.1567790508270264
    - -0.2094777375459671
    - 1.2241421937942505
    - 0.2880306839942932
    state_std:
    - 0.0396084263920784
    - 0.0823144018650055
    - 0.03415631875395775
    - 7.063790235406486e-06
    - 0.0009457952692173421
    - 0.0020147841423749924
    - 0.0007455302402377129
    - 0.06036824733018875
    - 0.37889373302459717
    - 4.371148406789871e-06
    - 0.27343782782554626
    - 0.17088516056537628
    - 0.11414728313684464
    - 0.19669997692108154
    - 0.38425782322883606
    - 0.14779534935951233
    - 0.5147414803504944
    wrench_mean:
    - 0.010395760647952557
    - -1.5404844284057617
    - -1.9252302646636963
    - 0.36499589681625366
    - 0.01177659910172224
    - -0.004906668793410063
    wrench_std:
    - 0.13058707118034363
    - 2.38655161857605
    - 2.8829967975616455
    - 0.5716907382011414
    - 0.03175462409853935
    - 0.010651260614395142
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
