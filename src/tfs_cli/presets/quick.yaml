# `tfs pipeline --preset quick`: every stage of the chain in minutes on a 2-core machine — a few
# episodes, the test preset's tiny models, one trial per cell. Its numbers mean nothing.
base: test
train_wm:
  steps: 30
  val_every: 30
train_policy:
  steps: 20
  val_every: 20
bench:
  trials: 1
  batch: 1
pipeline:
  episodes: 2
  primitives: 4
  valid_ratio: 0.0
  settings: [wiping, locking, wiping_p, swiping_p]
  estimate:
    eval_wm_s: 3.0
    figures_s: 3.0
  wm_seeds: {wrench: 1, none: 1, state: 1, rgb: 1}
  policy_seeds: {tacforesight: 1, dp_tf: 1}
