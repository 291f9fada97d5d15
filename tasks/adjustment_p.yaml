# Tube Adjustment & Insertion with a pose perturbation: while the tube is being adjusted, the
# rack is pushed to a new pose - a random 2-4 cm translation and 10-30 degree rotation within
# 0.3 s. A trial succeeds only if the policy still completes both stages.
base: adjustment
setting: pose perturbation
perturbation:
  type: pose
  delay: {uniform: [0.3, 1.5]}       # s after the adjustment push starts
  translation: {uniform: [0.02, 0.04]}
  rotation: {uniform: [10.0, 30.0]}  # deg, the sign is random
  duration: 0.3
