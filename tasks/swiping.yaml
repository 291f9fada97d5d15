# Card Swiping: the gripper holds a card and swipes it through the reader's slot. A bin of the
# slot counts when the card's centre passes it while the card is seated (its lower edge below
# the slot's rim by at least `seated_depth`, inside the slot).
type: swiping
title: Card Swiping
setting: nominal
horizon_s: 20.0
reader:
  x: {uniform: [0.44, 0.50]}
  y: {uniform: [-0.06, 0.02]}
  yaw: {uniform: [-10.0, 10.0]}              # deg, the slot's direction about world x
  slot_length: 0.20
  slot_width: 0.004
  slot_depth: 0.012
  wall: 0.010                     # wall thickness
  base: [0.05, 0.05]              # half width and height of the reader's base block
  friction: 0.35
card:
  size: [0.043, 0.0009, 0.027]    # half sizes (x along the slot, y thickness, z height)
  grasp_offset: 0.012             # card centre below the TCP along the tool axis
  mass: 0.006
  grip_force: 25.0
start:
  dx: {uniform: [-0.02, 0.02]}
  dy: {uniform: [-0.02, 0.02]}
  dz: {uniform: [0.04, 0.08]}
scoring:
  seated_depth: 0.004
  bins: 40
  success_score: 1.0
expert:
  force: 1.5                      # N pressing the card onto the slot floor
  speed: 0.04                     # m/s along the slot
  force_gain: 0.0006              # m per N of force error per frame
  reaction_delay: 0.2
perturbation: null
