# Vase Wiping: the gripper holds a sponge tool and wipes a marked arc over the vase's curved
# top. A path bin counts as wiped when the sponge crosses it with a normal force inside the band.
# `{uniform: [lo, hi]}` is sampled per episode from the seed; lengths in m, angles in degrees,
# times in s, forces in N.
type: wiping
title: Vase Wiping
setting: nominal
horizon_s: 24.0
vase:
  radius: {uniform: [0.08, 0.13]}          # the vase body is a horizontal cylinder (axis along x);
  length: 0.16                             # its top is 16-26 cm above the table
  x: {uniform: [0.40, 0.50]}               # task suite v2: placed anywhere in a 10 x 20 cm patch
  y: {uniform: [-0.10, 0.10]}
  mass: 1.5
  friction: 0.6
path:
  half_angle: 32.0              # the marked arc spans ±half_angle about the top
  bins: 40
  width: 0.02                   # m: the marked strip; wiping beside it along the vase does not count
  offset: {uniform: [-0.05, 0.05]}   # m: the strip's middle along the vase's axis from its centre
tool:
  handle: [0.020, 0.010, 0.030]   # half sizes of the grasped handle (x, y, z)
  sponge: [0.022, 0.016, 0.008]   # half sizes of the sponge under the handle
  grasp_offset: 0.012             # handle centre below the TCP along the tool axis
  mass: 0.06
  sponge_solref: [-400.0, -30.0]  # a soft sponge (direct stiffness, damping)
  grip_force: 45.0
start:                              # TCP offset from the home pose (independent of the vase)
  dx: {uniform: [0.06, 0.10]}
  dy: {uniform: [-0.02, 0.02]}
  dz: {uniform: [0.0, 0.03]}
scoring:
  force_band: [2.0, 14.0]         # normal force between sponge and vase that counts as wiping
  success_score: 1.0
expert:
  force: 6.0                      # N, normal force the demonstrator holds
  speed: 0.025                    # m/s along the arc
  force_gain: 0.0006              # m per N of force error per frame (integral force control)
  reaction_delay: 0.2             # s, how stale the demonstrator's view of the vase pose is
  approach_speed: 0.05            # m/s of the commanded TCP from the start pose to the arc
  turn_speed: 30.0                # deg/s of its rotation
  perception:                     # the demonstrator's estimate of the vase centre, drawn per episode:
    position: 0.004               #   up to 4 mm off in the table plane (the force loop finds the height)
    yaw: 0.0                      #   (a cylinder about x has no yaw to misjudge)
perturbation: null
