# Tube Adjustment & Insertion with a pose perturbation: while the tube is pressed against the
# fixture to turn it upright, the fixture is pushed to a new pose - a random 1-2 cm translation
# and 5-15 degree rotation within 0.3 s - which breaks the contact being adjusted. A trial
# succeeds only if the policy re-establishes it, finishes the adjustment and inserts the tube.
base: adjustment
setting: pose perturbation
horizon_s: 36.0                      # the nominal horizon and time to set the push up again
perturbation:
  type: pose
  delay: {uniform: [0.2, 0.6]}       # s after the tube first touches the fixture
  translation: {uniform: [0.01, 0.02]}   # m, in a random direction
  rotation: {uniform: [5.0, 15.0]}   # deg, the sign is random
  duration: 0.3
