# Wire Insertion: the gripper holds a ferrule near the tip of a flexible wire (a 1-D MuJoCo
# flexcomp with elasticity, clamped in the ferrule) and inserts the exposed tip into a socket
# hole with about 1 mm of clearance. Success only if the tip reaches the full insertion depth
# inside the hole. The demonstrator's estimate of the hole position is off by up to
# `expert.perception.position`, so it has to find the hole by touch (a spiral search).
# `{uniform: [lo, hi]}` is sampled per episode from the seed; lengths in m.
type: insertion
title: Wire Insertion
setting: nominal
horizon_s: 24.0
socket:
  x: {uniform: [0.36, 0.50]}          # task suite v2: anywhere in a 14 x 24 cm patch of the table
  y: {uniform: [-0.12, 0.12]}
  half_size: 0.02                   # outer half width of the socket block
  height: 0.03
  hole: 0.002                       # half width of the square hole (the wire's radius is 1.5 mm)
  depth: 0.025                      # hole depth
  chamfer: 0.001                    # 45-degree lead-in on the rim (a connector housing's 0.5-1 mm)
  insertion_depth: 0.015            # the tip must get this far below the rim
  friction: 0.3
wire:
  vertices: 9
  spacing: 0.005                    # m between vertices: 4 cm of wire, about 3.3 cm beyond the ferrule
  radius: 0.0015
  young: 2.0e8                      # Pa
  poisson: 0.3
  damping: 0.002
  mass: 0.004
ferrule:
  size: [0.008, 0.004, 0.012]       # half sizes; the pads hold its 8 mm faces
  grasp_offset: 0.004               # ferrule centre below the TCP along the tool axis
  mass: 0.01
  grip_force: 30.0
start:                              # TCP offset from the home pose, independent of the socket
  dx: {uniform: [0.06, 0.10]}
  dy: {uniform: [-0.02, 0.02]}
  dz: {uniform: [-0.04, 0.0]}
scoring:
  success_score: 1.0
expert:
  approach_speed: 0.05              # m/s of the commanded TCP on the way above the hole estimate
  perception:                       # the demonstrator's estimate of the hole: a random error of up to
    position: 0.003                 #   3 mm (radius, m) and
    yaw: 0.0                        #   no yaw (a square hole on a wire needs none), drawn per episode
  touch_force: 0.3                  # N (the wire bends: the force builds up slowly)
  press_force: 1.0                  # N held while searching
  search_pitch: 0.0008              # m of spiral radius per turn
  search_speed: 0.01                # m/s along the spiral
  force_gain: 0.0003
  reaction_delay: 0.2
perturbation: null
