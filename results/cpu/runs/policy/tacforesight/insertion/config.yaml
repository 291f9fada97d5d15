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
    - 0.4415556788444519
    - 0.000575044599827379
    - 0.14802221953868866
    - 1.0
    - 4.192638414224348e-08
    - -0.00020035462512169033
    - 4.103403838939812e-08
    - -1.0
    - -8.548281584808137e-07
    - 0.0031589611899107695
    - 0.0009879228891804814
    - 0.21462847292423248
    - 0.00022766529582440853
    - 0.8470744490623474
    - -0.00012353005877230316
    - 0.6327983140945435
    - 0.0013055317103862762
    state_std:
    - 0.03776878863573074
    - 0.05636783316731453
    - 0.07974082976579666
    - 4.140586042922223e-06
    - 5.852437243447639e-05
    - 0.0013619093224406242
    - 5.822952516609803e-05
    - 9.788440280544819e-08
    - 0.00022431228717323393
    - 1.9759161205001874e-06
    - 0.1007067933678627
    - 0.14862759411334991
    - 0.03285777196288109
    - 0.17371505498886108
    - 0.016060009598731995
    - 0.2437080293893814
    - 0.14242075383663177
    wrench_mean:
    - -0.00922398641705513
    - -0.0010362075408920646
    - 0.10083290189504623
    - 0.00022926213569007814
    - -0.002126276260241866
    - 3.9845897958912246e-07
    wrench_std:
    - 0.06387445330619812
    - 0.05920009687542915
    - 0.09088395535945892
    - 0.011730806902050972
    - 0.012842659838497639
    - 0.001998095540329814
  episodes:
    train: 141
    valid: 9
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
