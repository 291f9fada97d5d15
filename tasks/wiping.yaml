# Vase Wiping: the gripper holds a sponge tool and wipes a marked arc over the vase's curved
# top. A path bin counts as wiped when the sponge crosses it with a normal force inside the band.
# `{uniform: [lo, hi]}` is sampled per episode from the seed; lengths in m, angles in degrees,
# times in s, forces in N.
type: wiping
title: Vase Wiping
setting: nominal
horizon_s: 24.0
vase:
  radius: {uniform: [0.10, 0.12]}          # the vase body is a horizontal cylinder (axis along x)
  length: 0.16
  x: {uniform: [0.42, 0.48]}
  y: {uniform: [-0.03, 0.03]}
  mass: 1.5
  friction: 0.6
path:
  half_angle: 32.0              # the marked arc spans ±half_angle about the top
  bins: 40
tool:
  handle: [0.020, 0.010, 0.030]   # half sizes of the grasped handle (x, y, z)
  sponge: [0.022, 0.016, 0.008]   # half sizes of the sponge under the handle
  grasp_offset: 0.012             # handle centre below the TCP along the tool axis
  mass: 0.06
  sponge_solref: [-400.0, -30.0]  # a soft sponge (direct stiffness, damping)
  grip_force: 45.0
start:                              # TCP start offset from the pose above the arc's start
  dx: {uniform: [-0.02, 0.02]}
  dy: {uniform: [-0.02, 0.02]}
  dz: {uniform: [0.04, 0.08]}
scoring:
  force_band: [2.0, 14.0]         # normal force between sponge and vase that counts as wiping
  success_score: 1.0
expert:
  force: 6.0                      # N, normal force the demonstrator holds
  speed: 0.025                    # m/s along the arc
  force_gain: 0.0006              # m per N of force error per frame (integral force control)
  reaction_delay: 0.2             # s, how stale the demonstrator's view of the vase pose is
perturbation: null
