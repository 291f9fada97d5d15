# Vase Wiping with a height perturbation: once the wipe has covered a random fraction of the arc
# (so the sponge is in contact), the vase's platform moves up or down by a random 1-3 cm within
# about 0.3 s. A trial succeeds only if the whole
# arc is wiped afterwards (score 100%).
base: wiping
setting: height perturbation
perturbation:
  type: height
  at_progress: {uniform: [0.2, 0.6]}         # fraction of the arc wiped when it starts
  magnitude: {uniform: [0.01, 0.03]}         # m, the sign is random
  duration: 0.3                   # s
  stable_contact: 0.2             # s of in-band force that ends the recovery
