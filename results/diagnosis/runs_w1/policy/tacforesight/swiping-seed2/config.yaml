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
      pose_weight: 1.0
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
    seed: 2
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
  - swiping
  store: /work/runs/work3/data/store.h5
  vision_weights: null
  latents: features/wm/wm-default
  latents_file: /work/runs/exp/runs_marks/wm/default/latents.h5
  latent_dim: 128
  wm_horizon: 8
  wm: /work/runs/exp/runs_marks/wm/default
  stats:
    action_min:
    - -0.014188769273459911
    - -0.011092032305896282
    - -0.012699347920715809
    - -0.004461962264031172
    - -0.009311447851359844
    - -0.058967482298612595
    - 0.0
    action_max:
    - 0.014701229520142078
    - 0.009277727454900742
    - 0.013559220358729362
    - 0.004872472956776619
    - 0.0026842430233955383
    - 0.058995094150304794
    - 0.0
    state_mean:
    - 0.4473724961280823
    - -0.017605675384402275
    - 0.14217446744441986
    - 0.9892711639404297
    - 0.0224408358335495
    - -0.00018529944645706564
    - 0.02244093455374241
    - -0.9892721176147461
    - 2.4443064830848016e-05
    - 0.0005052086198702455
    - -0.03127788379788399
    - 0.2285456359386444
    - -0.008121389895677567
    - 0.8560863137245178
    - 0.0029508809093385935
    - 0.6279202103614807
    - -0.06442400068044662
    state_std:
    - 0.044881295412778854
    - 0.04147304594516754
    - 0.06938600540161133
    - 0.010853014886379242
    - 0.1443457305431366
    - 0.0015292710158973932
    - 0.14434577524662018
    - 0.01085362583398819
    - 0.0005259853205643594
    - 1.880206764326431e-05
    - 0.0721210166811943
    - 0.17261600494384766
    - 0.03320079669356346
    - 0.1923719048500061
    - 0.018182450905442238
    - 0.20474450290203094
    - 0.17091619968414307
    wrench_mean:
    - -0.3619381785392761
    - 0.02922288328409195
    - -0.4242645800113678
    - -0.006511859595775604
    - -0.07074981182813644
    - -0.00045575451804324985
    wrench_std:
    - 0.6494265794754028
    - 0.24903135001659393
    - 0.6903174519538879
    - 0.054870858788490295
    - 0.12678980827331543
    - 0.004821767099201679
  episodes:
    train: 138
    valid: 12
    train_frames: 48674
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
