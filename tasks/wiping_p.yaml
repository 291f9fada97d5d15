# Vase Wiping with a height perturbation: at a random time in the window, the vase's platform
# moves up or down by a random 1-3 cm within about 0.3 s. A trial succeeds only if the whole
# arc is wiped afterwards (score 100%).
base: wiping
setting: height perturbation
perturbation:
  type: height
  window: {uniform: [3.5, 7.0]}              # s after the episode starts (the wipe runs from about 2.5 to 8 s)
  magnitude: {uniform: [0.01, 0.03]}         # m, the sign is random
  duration: 0.3                   # s
  stable_contact: 0.2             # s of in-band force that ends the recovery
