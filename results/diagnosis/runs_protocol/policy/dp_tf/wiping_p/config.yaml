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
    steps: 5977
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
  - wiping_p
  - wiping
  store: /work/runs/work3/data/store.h5
  vision_weights: null
  stats:
    action_min:
    - -0.01433083787560463
    - -0.020928995683789253
    - -0.020108450204133987
    - -0.1070692390203476
    - -0.00814880896359682
    - -0.008200189098715782
    - 0.0
    action_max:
    - 0.011333918198943138
    - 0.020000843331217766
    - 0.03146558254957199
    - 0.07079031318426132
    - 0.004683502949774265
    - 0.004551537334918976
    - 0.0
    state_mean:
    - 0.45294126868247986
    - 0.04111907631158829
    - 0.2746577560901642
    - 0.9999999403953552
    - 6.639339699177071e-05
    - 0.00040113358409143984
    - 0.00011755593732232228
    - -0.9013634920120239
    - 0.19562466442584991
    - 0.015466464683413506
    - 0.14829394221305847
    - 0.1481872946023941
    - 0.04258810728788376
    - 1.162498116493225
    - -0.1912754476070404
    - 1.22334623336792
    - 0.26622697710990906
    state_std:
    - 0.0404534712433815
    - 0.08302406221628189
    - 0.035049960017204285
    - 7.132123300834792e-06
    - 0.0010269788326695561
    - 0.002016997430473566
    - 0.0007624301942996681
    - 0.061808109283447266
    - 0.38199567794799805
    - 2.3874652470112778e-05
    - 0.2766975462436676
    - 0.17454175651073456
    - 0.11272459477186203
    - 0.20330379903316498
    - 0.38709503412246704
    - 0.1492927521467209
    - 0.5162250995635986
    wrench_mean:
    - -0.0034763524308800697
    - -1.2731382846832275
    - -2.09639573097229
    - 0.30109378695487976
    - 0.009891746565699577
    - -0.004445936065167189
    wrench_std:
    - 0.3631083071231842
    - 2.619703531265259
    - 3.27095890045166
    - 0.6269697546958923
    - 0.08482063561677933
    - 0.01244505774229765
  episodes:
    train: 262
    valid: 38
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
