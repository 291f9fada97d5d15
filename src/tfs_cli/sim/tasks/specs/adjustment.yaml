# Tube Adjustment & Insertion: the tube is grasped tilted in the pads' plane (and off-centre).
# Stage 1: make it upright in the hand - loosen the grip and push its lower part against the
# fixture so that it turns between the pads - and hold it upright. Stage 2: insert it into
# the rack's hole (0.5 mm clearance per side). Score 50% after stage 1, 100% after both.
# `{uniform: [lo, hi]}` is sampled per episode from the seed; lengths in m, angles in degrees.
type: adjustment
title: Tube Adjustment & Insertion
setting: nominal
horizon_s: 30.0                      # task suite v2: the start is away from both fixture and rack
tube:
  radius: 0.008                      # half width of the square tube
  half_length: 0.05
  tilt: {uniform: [10.0, 20.0]}      # deg in the pads' plane; the side is random
  offset: {uniform: [-0.003, 0.003]} # m, off-centre across the pads' width
  grasp_offset: 0.012                # tube centre below the TCP along the tool axis
  mass: 0.03
  grip_force: 40.0                   # N holding; the expert loosens it to adjust
fixture:                             # task suite v2: fixture and rack anywhere in 10 x 12 cm patches
  x: {uniform: [0.38, 0.48]}
  y: {uniform: [0.06, 0.18]}
  size: [0.01, 0.05, 0.015]          # half sizes of the low wall
  friction: 0.3
rack:
  x: {uniform: [0.40, 0.52]}
  y: {uniform: [-0.14, -0.02]}
  yaw: {uniform: [-20.0, 20.0]}      # deg
  half_size: 0.03
  height: 0.03
  hole: 0.0085                       # half width of the square hole (the tube's is 8 mm)
  depth: 0.022
  chamfer: 0.0015                    # 45-degree lead-in on the hole's rim (a rack's countersink)
  insertion_depth: 0.015
  friction: 0.3
start:                               # TCP offset from the home pose, independent of fixture and rack
  dx: {uniform: [0.06, 0.10]}
  dy: {uniform: [-0.02, 0.02]}
  dz: {uniform: [-0.04, 0.0]}
scoring:
  upright_tolerance: 3.0             # deg
  upright_hold: 0.5                  # s the tube must stay upright in the grasp for stage 1
  success_score: 1.0
expert:
  approach_speed: 0.05               # m/s of the commanded TCP on the way to the fixture
  adjust_grip: 10.0                  # N while pushing against the fixture
  push_speed: 0.015                  # m/s
  stop_tilt: 1.0                     # deg: stop pushing
  touch_force: 1.0
  press_force: 2.0
  search_pitch: 0.001
  search_speed: 0.01
  force_gain: 0.0004
  reaction_delay: 0.2
  replan_shift: 0.003                # m the seen fixture may move before the push is set up again
  perception:                        # the demonstrator's estimates, drawn per episode for the fixture and the rack:
    position: 0.003                  #   up to 3 mm off in the table plane
    yaw: 2.0                         #   and 2 degrees (the square tube fits the hole up to 3.4 degrees)
perturbation: null
