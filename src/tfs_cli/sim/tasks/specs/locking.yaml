# Bulb Insertion & Locking: the gripper holds a bulb by its square cap; its base carries two
# bayonet pins. Stage 1: insert the base into the socket so that both pins go down the
# vertical channels to the bottom of the L-slots. Stage 2: twist the bulb along the slots'
# horizontal channels until it locks at their end. Score 50% after stage 1, 100% after both.
# `{uniform: [lo, hi]}` is sampled per episode from the seed; lengths in m, angles in degrees.
type: locking
title: Bulb Insertion & Locking
setting: nominal
horizon_s: 24.0                      # task suite v2: the start is away from the socket
socket:
  x: {uniform: [0.38, 0.50]}         # task suite v2: anywhere in a 12 x 20 cm patch
  y: {uniform: [-0.10, 0.10]}
  yaw: {uniform: [-40.0, 40.0]}      # where the slots' vertical channels are
  inner_radius: 0.0165               # the bulb base's radius plus clearance
  wall: 0.006
  height: 0.025
  segments: 24                       # box segments of the ring wall
  lock_angle: 90.0                   # twist from the entry to the end of the horizontal channel
  channel: [0.0035, 0.0085]          # height band of the horizontal channel above the socket floor
  friction: 0.4
  chamfer: 0.0015                    # 45-degree lead-in on the rim's inner edge (a lamp socket's)
bulb:
  base: [0.015, 0.006]               # base cylinder radius and half height
  pin: [0.0045, 0.0015, 0.0015]      # pin half sizes (radial, tangential, vertical); the pin centre sits at the base's rim
  pin_height: 0.006                  # pin centre above the base bottom
  neck: [0.012, 0.012]               # glass neck radius and half height, above the base
  cap: [0.012, 0.010, 0.015]         # the square cap the gripper holds (half sizes)
  grasp_offset: 0.010                # cap centre below the TCP along the tool axis
  mass: 0.05
  grip_force: 40.0
start:                               # TCP offset from the home pose, independent of the socket
  dx: {uniform: [0.06, 0.10]}
  dy: {uniform: [-0.02, 0.02]}
  dz: {uniform: [-0.04, 0.0]}
scoring:
  lock_tolerance: 4.0                # deg short of the lock angle that still locks
  success_score: 1.0
expert:
  approach_speed: 0.05               # m/s of the commanded TCP on the way above the socket
  insert_force: 3.0                  # N felt when the base seats
  twist_speed: 45.0                  # deg/s
  press_force: 2.0                   # N held down while twisting
  force_gain: 0.0004
  reaction_delay: 0.2
  turn_speed: 30.0                   # deg/s of the tool's turn toward the entries on the approach
  rim_lift: 0.01                     # m: a touch with the base this far above the floor is the rim
  seek_speed: 20.0                   # deg/s of the to-and-fro turn that finds the entries by touch
  seek_step: 5.0                     # deg added to its amplitude at each reversal
  seek_range: 25.0                   # deg, its largest amplitude
  perception:                        # the demonstrator's estimate of the socket, drawn per episode:
    position: 0.002                  #   up to 2 mm off in the table plane
    yaw: 10.0                        #   and 10 degrees (beyond about 7 the pins land on the rim: the seek)
perturbation: null
