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
  store: /work/runs/work3/data/store.h5
  vision_weights: null
  stats:
    action_min:
    - -0.014262289740145206
    - -0.02025996334850788
    - -0.01730482466518879
    - -0.1070636585354805
    - -0.007838387973606586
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
    - 0.45256751775741577
    - 0.044388867914676666
    - 0.2724282443523407
    - 0.9999999403953552
    - 8.169720240402967e-05
    - 0.00034245781716890633
    - 0.0001309020008193329
    - -0.8978902101516724
    - 0.21573837101459503
    - 0.015442745760083199
    - 0.16204658150672913
    - 0.1545277088880539
    - 0.047020163387060165
    - 1.1623038053512573
    - -0.21128977835178375
    - 1.2241472005844116
    - 0.29270702600479126
    state_std:
    - 0.0389881506562233
    - 0.08238238841295242
    - 0.03468913584947586
    - 6.995738203841029e-06
    - 0.0009447167394682765
    - 0.0020133403595536947
    - 0.0007469579577445984
    - 0.06026682257652283
    - 0.37871214747428894
    - 4.3692139115592e-06
    - 0.2749512195587158
    - 0.16935761272907257
    - 0.1106913760304451
    - 0.19728906452655792
    - 0.384866327047348
    - 0.14941124618053436
    - 0.5139976739883423
    wrench_mean:
    - 0.010419255122542381
    - -1.5640698671340942
    - -1.888993501663208
    - 0.3706530034542084
    - 0.0116950124502182
    - -0.004970941226929426
    wrench_std:
    - 0.12999874353408813
    - 2.3450820446014404
    - 2.875523328781128
    - 0.562059223651886
    - 0.03164757788181305
    - 0.010608945041894913
  episodes:
    train: 137
    valid: 13
    train_frames: 53652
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
