# The default preset: every key that exists, with its unit. Other presets name `base: cpu`
# and override only what differs. Unknown keys are an error.
sim:
  rates:
    physics_hz: 600        # physics steps per second (dt = 1/600 s)
    wrench_hz: 120         # wrist F/T samples per second
    frame_hz: 30           # RGB, tactile, state and control per second
  controller:
    stiffness_pos: 600.0   # N/m, task-space translational stiffness
    stiffness_rot: 60.0    # N·m/rad, task-space rotational stiffness
    damping_ratio: 1.0     # of the apparent (operational-space) mass
    nullspace_stiffness: 20.0   # N·m/rad, posture pull toward home
    nullspace_damping: 2.0      # N·m·s/rad
    model_update_hz: 60    # Hz, how often J, Λ and the nullspace projector are refreshed
    home: [0.0, -0.247, 0.0, 0.909, 0.0, 1.156, 0.0]   # rad, joint1..joint7
  gripper:
    force_limit: 60.0      # N, grip force at saturation
  camera:
    width: 96              # px
    height: 96             # px
    fovy: 58.0             # deg, vertical field of view of the square crop
  wrench:
    force_noise: 0.03      # N, std of white noise per sample
    torque_noise: 0.002    # N·m, std of white noise per sample
  tactile:
    normal_compliance: 10.0  # mm of marker dz per MPa of pressure: gel thickness / Young's modulus (2 mm / 0.2 MPa)
    lateral_gain: 0.15     # mm of dx, dy per unit gradient of the dz potential (taxel units)
    shear_compliance: 30.0 # mm of marker shear per MPa of traction: gel thickness / shear modulus (2 mm / 0.067 MPa)
    friction: 1.0          # pad friction coefficient used for the local slip cap
    spread: 1.0            # taxels, std of the elastomer's Gaussian spreading kernel
    time_constant: 0.05    # s, first-order elastomer response
    latency_frames: 1      # frames of marker-tracking latency
    noise: 0.003           # mm, std of white noise per channel
render:
  width: 640               # px, third-person view of `tfs sim render`
  height: 480
wm:                        # TacForceWM (nets/wm.py); sizes here, the paper's in paper.yaml
  dim: 128                 # latent width D
  horizon: 8               # H, frames in a chunk
  offset: 8                # Δ, frames ahead the chunk is forecast (267 ms at 30 Hz)
  tokenizer:
    channels: 8            # first CNN stage; doubles at each stride-2 level
    levels: 3              # 35 x 20 → 5 x 3 patch tokens per finger (paper.yaml: 2 levels, 9 x 5)
    layers: 2
    heads: 4
  force:
    channels: 64
    dilations: [1, 2, 4, 8]
  predictor:
    layers: 3
    heads: 4
train_wm:
  steps: 3000
  batch: 32
  lr: 0.0003
  warmup: 200              # steps of linear warm-up before the cosine decay
  weight_decay: 0.05
  clip: 1.0                # gradient norm
  lambda_dyn: 1.0
  lambda_sig: 0.09
  slices: 256              # SIGReg random directions per step
  val_every: 250
  val_batches: 8
  memory_gb: 8.0           # GiB the training windows may hold; above it they are read in blocks of episodes (tfs_cli.train.blocks)
  seed: 0
  log: none               # also send the metrics to: tensorboard (<run>/tensorboard) or wandb (<run>/wandb, offline)
policy:                    # the policies (methods/tacforesight and the baselines); the paper's sizes in paper.yaml
  vision:
    name: small_cnn        # small_cnn (trained), resnet18 (trained, GroupNorm), dinov2_small (frozen, cached) or
                           # spatial_ae (the in-domain keypoint encoder of `tfs train vision`, frozen, cached)
    dim: 64                # feature width of small_cnn
    widths: [16, 32, 64, 128]  # small_cnn's channels per stride-2 level (multiples of 8); 8-16-32-64 is 20% cheaper
                           # per step but lowered both cells of its paired check (docs/performance.md)
    pool: spatial_softmax  # last-map pooling of the trained encoders: spatial_softmax (keeps image positions) or avg
    keypoints: 32          # spatial_softmax keypoint maps (each gives an x, y)
    crop: 0.9              # random-crop side fraction of trained encoders (centre crop at run time)
    pose_weight: 1.0       # weight of the auxiliary pose loss of a trained encoder: an MLP on its features regresses the
                           # objects' poses in the TCP frame (standardised MSE, simulator labels, training only; 0: none)
    pose_settings: [swiping, swiping_p]   # the settings whose policies train with it ([]: every setting): where its
                           # paired check was positive (docs/benchmark.md#the-cpu-protocol)
    image_size: 224        # px, DINOv2 input side
  obs_steps: 1             # RGB frames in the observation (the current one)
  state_history: 2         # K, proprio states in the history (current and previous)
  horizon: 16              # L, actions per predicted chunk (533 ms)
  action_frame: step       # chunk actions relative to the TCP at their own frame (step) or at re-planning (chunk)
  execute: 8               # n, actions executed before re-planning
  width: 128               # d, common width of the tactile, vision and fused features
  heads: 4                 # cross-attention heads
  cond_dim: 256            # condition encoder output
  unet:
    down_dims: [64, 128]   # channels per level (2 levels: 16 → 8 steps); paper.yaml: 3 levels
    kernel: 5
    step_embed: 64
  flow_steps: 10           # Euler steps of the flow ODE at inference
  time_law: beta           # flow-matching time law: beta (favours the noisy end) or uniform
train_policy:
  steps: 3000              # at least; more where they would give fewer than min_epochs passes (train/budget.py)
  min_epochs: 3.5          # passes over the setting's training frames the steps must give at least (0: steps
                           # alone): Adjustment 5.5k steps, Adjustment-P 11.5k, Wiping-P 6.0k, Swiping-P 5.2k
                           # (docs/benchmark.md#the-cpu-protocol)
  batch: 64
  lr: 0.0003
  warmup: 200
  weight_decay: 0.000001
  clip: 1.0
  ema: 0.999               # EMA decay cap; the decay ramps as 1 − (1 + step)^−0.75 up to it
  val_every: 500
  val_batches: 4
  memory_gb: 8.0           # GiB the training samples may hold; above it they are read in blocks of episodes
  seed: 0
  log: none               # also send the metrics to: tensorboard (<run>/tensorboard) or wandb (<run>/wandb, offline)
train_vision:              # `tfs train vision` (train/vision.py): the frozen in-domain camera encoder (spatial_ae)
  steps: 3000
  batch: 64
  lr: 0.001
  warmup: 100
  weight_decay: 0.0
  clip: 1.0
  val_every: 500
  frames: 40000            # training frames, spread evenly over the training episodes (1.1 GB at 96 x 96)
  val_frames: 2000         # validation frames of the held-out episodes
  decoder_side: 24         # px, side of the reconstructed image
  reconstruction_weight: 1.0   # weight of the reconstruction MSE (the spatial autoencoder's objective)
  pose_weight: 0.0         # weight of the objects' poses in the TCP frame, standardised MSE (simulator labels; 0: none)
  seed: 0
  log: none               # also send the metrics to: tensorboard (<run>/tensorboard) or wandb (<run>/wandb, offline)
bench:                     # `tfs bench` (bench/); docs/benchmark.md
  trials: 20               # trials per method and task setting (the paper's 20)
  seed_base: 100000        # trial k of every setting runs seed seed_base + k (collect's seeds start at 0)
  batch: 10                # trials of one setting stepped in lockstep per job (policy calls shared)
  device: cpu              # torch device the policies run on (cpu, cuda, mps)
  row_wise: false          # call a learned policy one row at a time (batch-invariant, a call per row; bench/rowwise.py)
  timeline_hz: 5           # Hz, samples of each trial's timeline in its record (a divisor of frame_hz)
  stall_s: 5.0             # s, the final window the failure classes read: no progress in it is a stall
baselines:                 # the five baselines (docs/methods.md); their encoders and heads use policy.* sizes
  dp:                      # Diffusion Policy and DP+Tactile+Force (methods/dp, methods/dp_tf); FoAR uses the same head
    train_steps: 100       # DDPM noise levels in training (squared-cosine betas)
    prediction: sample     # what the network predicts: sample (the clean chunk) or epsilon (the noise, Diffusion Policy's
                           # default, whose encoders collapsed at this budget: docs/results.md#the-baselines-diffusion-target)
    inference_steps: 10    # DDIM denoising steps (network calls) per chunk at run time, eta 0
    tactile_channels: 8    # dp_tf's (and parallel_fusion's) tactile encoder: channels of the first CNN stage (doubling per level)
    tactile_levels: 3      # its stride-2 stages (35 x 20 → 5 x 3 patch tokens per finger)
    tactile_layers: 1      # its Transformer layers over both fingers' tokens
    tactile_width: 64      # its Transformer's width (the [CLS] output is mapped to policy.width)
    force_channels: 32     # dp_tf's (and parallel_fusion's) wrench encoder: channels of its causal convolutions
    force_dilations: [1, 2, 4, 8]   # its causal-conv dilations, in 120 Hz samples
  foar:                    # FoAR (methods/foar/model.py, methods/foar/runtime.py); wrench history H = wm.horizon frames
    future_frames: 8       # F, frames after t whose wrench gives the label "contact ahead" (267 ms at 30 Hz)
    force_threshold: 1.0   # N, |F| above which a wrench sample is contact (free-space demos stay under 0.7)
    torque_threshold: 0.2  # N·m, |τ| above which a wrench sample is contact (free-space demos under 0.08)
    bce_weight: 0.1        # weight of the contact BCE added to the diffusion loss
    shift: 0.003           # m, move of the position delta along the motion when contact is predicted, not felt
  kinedex:                 # KineDex (methods/kinedex/model.py, methods/kinedex/runtime.py): DP head + contact-force head + force loop
    train_steps: 100       # DDPM noise levels in training (squared-cosine betas)
    prediction: epsilon    # epsilon or sample, as baselines.dp.prediction
    inference_steps: 10    # DDIM denoising steps (network calls) per chunk at run time, eta 0
    tactile_channels: 8    # tactile encoder on the current frame: channels of the first CNN stage (doubling per level)
    tactile_levels: 3      # its stride-2 stages (35 x 20 → 5 x 3 patch tokens per finger)
    tactile_layers: 1      # its Transformer layers over both fingers' tokens
    tactile_width: 64      # its Transformer's width (the [CLS] output is mapped to policy.width)
    force_weight: 0.1      # weight of the force head's MSE (normalised F_z units) added to the epsilon MSE
    force_gain: 0.3        # g, fraction of the force gap closed per 30 Hz step: offset += g·(F̂ − F)/K
    force_limit: 0.01      # m, clamp of the offset along the tool axis (≈ 6 N at K, the wiping force)
    stiffness: 600.0       # N/m, K: must equal sim.controller.stiffness_pos
  rdp:                     # Reactive Diffusion Policy (methods/rdp/model.py, methods/rdp/runtime.py): tokenizer + latent DP
    train_steps: 100       # DDPM noise levels of the latent diffusion (squared-cosine betas)
    prediction: epsilon    # epsilon or sample, as baselines.dp.prediction
    inference_steps: 10    # DDIM denoising steps per latent at run time, eta 0
    feedback: wrench       # fast feedback of the decoder: wrench (6-D, normalised frame mean) or tactile (PCA)
    pca_dims: 15           # tactile PCA components (with feedback tactile)
    pca_frames: 50000      # at most this many training frames (evenly spaced over every episode) fit the PCA when
                           # the training frames exceed train_policy.memory_gb; below it, every frame
    downsample: 4          # r, action steps per latent step (a power of two dividing policy.horizon)
    latent_channels: 4     # C, channels per latent step (at most 7)
    encoder_channels: 64   # width of the action encoder's 1-D convolutions
    decoder_hidden: 64     # GRU width of the decoder
    kl_weight: 1.0e-4      # weight of the mean per-element KL to N(0, I) beside the L1 reconstruction
    latent_weight: 1.0     # weight of the latent-diffusion epsilon MSE in the joint loss
pipeline:                  # `tfs pipeline` (pipeline/plan.py): what the whole chain collects, trains and benchmarks
  episodes: 150            # demos per task setting (perturbation settings: recovery demos); the rounds whose
                           # policies learned used 144–160 (docs/results.md)
  primitives: 100          # press / twist / slide episodes for the world model
  valid_ratio: 0.1         # episodes held out for validation in the training store
  settings: [wiping, swiping, adjustment, locking, insertion, wiping_p, swiping_p, adjustment_p]
  methods: [tacforesight, dp, dp_tf, kinedex, foar, rdp]
  ablations: [parallel_fusion, no_force_condition, no_predicted_tactile, no_cross_attention, no_adaptive_gate]   # on wiping, wiping_p, swiping_p
  wm_conditions: [wrench, none, state, rgb]
  shared_tokenizer: true   # every other world model trains on the frozen tokenizer of the wrench model of seed 0
                           # (`tfs train wm --tokenizer`): Table II's forecasts in one latent space, at a fraction
                           # of the cost (docs/models.md)
  wm_seeds:                # training seeds per world-model condition (Table II: mean ± std over them); the policies
    wrench: 3              # read seed 0
    none: 3
    state: 3
    rgb: 1                 # its image CNN makes a seed cost as much as a wrench model's (docs/performance.md)
  policy_seeds:            # training seeds per learned method (train_policy.seed 0, 1, …), each benched on the same
    tacforesight: 3        # 20 trials: its cells give the mean over seeds with their spread (docs/report.md);
    dp_tf: 3               # the best baseline of the first edition; the ablations' Ours is these seeds
    dp: 1
    kinedex: 1
    foar: 1
    rdp: 1
    parallel_fusion: 1
    no_force_condition: 1
    no_predicted_tactile: 1
    no_cross_attention: 1
    no_adaptive_gate: 1
  expert: true             # bench the scripted experts too (the ceiling row)
  workers: 2               # processes for collect and bench, and trainings run side by side (one thread each)
  references: [zero, mean, replay]   # the blind reference rows benched beside the expert (docs/benchmark.md)
  estimate:                # fixed seconds of the small stages; everything else is measured (tfs_cli.pipeline.calibration)
    validate_s: 2.0
    convert_frame_s: 0.00065  # per frame written into the training store (584,749 frames in 373 s, 12-18, Zen 3)
    job_start_s: 8.0       # a training job's process: start, imports, reading its store
    eval_wm_s: 30.0        # a world model's evaluation on the held-out windows (36 s in all with the job's start, 12-19, Zen 3)
    figures_s: 90.0        # and Fig. 5's replay of the held-out Locking and Wiping episodes (109 and 158 s in all)
    reference_s: 5.0       # fitting a mean or replay reference
    report_s: 5.0
