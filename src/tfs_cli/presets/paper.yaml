# The paper's platform sizes (GPU machines). The wrist camera keeps the 96 x 96 default of
# the policy's input unless a run overrides it.
base: cpu
render:
  width: 1280
  height: 960
