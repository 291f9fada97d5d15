# Card Swiping: the gripper holds a card and swipes it through the reader's slot. A bin of the
# slot counts when the card's centre passes it while the card is seated (its lower edge below
# the slot's rim by at least `seated_depth`, inside the slot).
type: swiping
title: Card Swiping
setting: nominal
horizon_s: 20.0
reader:
  x: {uniform: [0.42, 0.52]}                 # task suite v2: anywhere in a 10 x 16 cm patch
  y: {uniform: [-0.10, 0.06]}
  yaw: {uniform: [-15.0, 15.0]}              # deg, the slot's direction about world x
  slot_length: 0.20
  slot_width: 0.004
  slot_depth: 0.012
  wall: 0.010                     # wall thickness
  chamfer: 0.001                  # 45-degree bevel on the walls' inner top edges (a reader's flared entry)
  base: [0.05, 0.05]              # half width and height of the reader's base block
  friction: 0.35
card:
  size: [0.043, 0.0009, 0.027]    # half sizes (x along the slot, y thickness, z height)
  grasp_offset: 0.012             # card centre below the TCP along the tool axis
  mass: 0.006
  grip_force: 25.0
start:                            # TCP offset from the home pose, independent of the reader
  dx: {uniform: [0.06, 0.10]}
  dy: {uniform: [-0.02, 0.02]}
  dz: {uniform: [-0.04, 0.0]}
scoring:
  seated_depth: 0.004
  bins: 40
  success_score: 1.0
expert:
  force: 1.5                      # N pressing the card onto the slot floor
  speed: 0.04                     # m/s along the slot
  force_gain: 0.0006              # m per N of force error per frame
  reaction_delay: 0.2
  approach_speed: 0.05            # m/s of the commanded TCP from the start pose to above the slot
  turn_speed: 30.0                # deg/s of its rotation
  perception:                     # the demonstrator's estimate of the reader, drawn per episode:
    position: 0.003               #   up to 3 mm off in the table plane
    yaw: 1.5                      #   and 1.5 degrees
perturbation: null
