# Card Swiping with an angle perturbation: mid-swipe (when the swipe has covered a random
# fraction of the slot) the reader rotates about its vertical axis by a random 5-15 degrees
# within about 0.3 s. A trial succeeds only if the card then completes the swipe (score 100%).
base: swiping
setting: angle perturbation
perturbation:
  type: angle
  at_progress: {uniform: [0.3, 0.6]}         # fraction of the slot covered when it starts
  magnitude: {uniform: [5.0, 15.0]}          # deg, the sign is random
  duration: 0.3
  stable_contact: 0.2             # s seated again that ends the recovery
