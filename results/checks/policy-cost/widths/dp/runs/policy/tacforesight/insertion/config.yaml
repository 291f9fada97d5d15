model: tacforesight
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
  - insertion
  store: data/store.h5
  vision_weights: null
  latents: features/wm/wm-default
  latents_file: runs/wm/default/latents.h5
  latent_dim: 128
  wm_horizon: 8
  wm: runs/wm/default
  stats:
    action_min:
    - -0.00736392242833972
    - -0.00546093238517642
    - -0.01280066929757595
    - -0.001421347027644515
    - -0.008861374109983444
    - -0.000495362386573106
    - 0.0
    action_max:
    - 0.0022944794036448
    - 0.005217293743044138
    - 0.0002107787731802091
    - 0.0015906632179394364
    - 0.0018605138175189495
    - 0.0004866821109317243
    - 0.0
    state_mean:
    - 0.44188621640205383
    - -0.0007230794290080667
    - 0.14783543348312378
    - 1.0
    - 1.3966291589895263e-07
    - -0.00019870742107741535
    - 1.328562291291746e-07
    - -1.0
    - -2.102272674164851e-06
    - 0.0031589725986123085
    - -0.0012120890896767378
    - 0.2162260115146637
    - -0.0003919603768736124
    - 0.8485894203186035
    - 0.0001768726360751316
    - 0.6327149271965027
    - -0.001747727394104004
    state_std:
    - 0.036869194358587265
    - 0.05709495395421982
    - 0.07992833107709885
    - 4.106017058802536e-06
    - 5.902480552322231e-05
    - 0.0013551999581977725
    - 5.873393820365891e-05
    - 9.937971867657325e-08
    - 0.000226295756874606
    - 2.00390877580503e-06
    - 0.10203342139720917
    - 0.1481267809867859
    - 0.032681602984666824
    - 0.1712784320116043
    - 0.016164686530828476
    - 0.24375443160533905
    - 0.14361457526683807
    wrench_mean:
    - -0.009047888219356537
    - -0.0016588562866672873
    - 0.09836452454328537
    - 0.00036879992694593966
    - -0.00208793836645782
    - 2.1067276634312293e-07
    wrench_std:
    - 0.06504780799150467
    - 0.0595976896584034
    - 0.0954928994178772
    - 0.011837262660264969
    - 0.013142893090844154
    - 0.0019975174218416214
  episodes:
    train: 138
    valid: 12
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
