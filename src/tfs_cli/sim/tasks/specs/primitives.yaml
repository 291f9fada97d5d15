# Contact primitives for world-model pretraining and the tactile t-SNE: the gripper holds an
# object (a box or a cylinder of random size) and presses it on a surface patch, twists it on
# the patch, or slides it across the patch. The patch's friction and contact stiffness are
# drawn per episode; the primitive's name is an episode attribute. Score: the fraction of the
# primitive's motion spent in contact (normal force above 0.5 N); success at 0.9.
type: primitives
title: Contact primitives
setting: press, twist or slide
horizon_s: 16.0
primitives: [press, twist, slide]      # one is drawn per episode
object:
  shape: {choice: [box, cylinder]}
  half_width: {uniform: [0.008, 0.014]}   # across the pads (m); the cylinder's radius
  half_length: {uniform: [0.008, 0.02]}   # along the pads, box only
  half_height: {uniform: [0.02, 0.03]}
  grasp_offset: 0.008
  mass: 0.05
  grip_force: {uniform: [20.0, 45.0]}
surface:
  x: {uniform: [0.38, 0.50]}
  y: {uniform: [-0.10, 0.10]}
  friction: {uniform: [0.3, 1.0]}
  timeconst: {uniform: [0.004, 0.03]}     # s, contact stiffness: small is hard, large is soft
press:
  peak_force: {uniform: [5.0, 20.0]}
  cycles: {choice: [1, 2]}
  period: {uniform: [1.5, 3.0]}           # s per cycle
twist:
  force: {uniform: [3.0, 10.0]}
  angle: {uniform: [20.0, 60.0]}          # deg, the sign is random
  speed: {uniform: [30.0, 60.0]}          # deg/s
slide:
  force: {uniform: [2.0, 8.0]}
  distance: {uniform: [0.03, 0.08]}
  speed: {uniform: [0.02, 0.05]}          # m/s
  heading: {uniform: [-180.0, 180.0]}     # deg in the table plane
start:
  dx: {uniform: [-0.02, 0.02]}
  dy: {uniform: [-0.02, 0.02]}
  dz: {uniform: [0.03, 0.06]}
scoring:
  contact_force: 0.5
  success_score: 0.9
expert:
  touch_force: 1.0
  force_gain: 0.0004
  reaction_delay: 0.2
perturbation: null
