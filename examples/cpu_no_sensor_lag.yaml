# The world models of the cpu pipeline on data whose tactile sensor has no latency and no gel lag:
# how much of the forecast's anticipation lead and of wrench conditioning's gain (the paper's Fig. 5a
# and Table II) the sensor model alone explains (docs/results.md). Collects every setting and the
# primitives again with the sensor changed, trains and evaluates the wrench and none world models
# with three seeds each, and no policy:
#
#     tfs pipeline --preset examples/cpu_no_sensor_lag.yaml --out runs_no_lag
base: cpu
sim:
  tactile:
    latency_frames: 0      # frames of marker-tracking latency (cpu: 1)
    time_constant: 0.0     # s, the elastomer's first-order response: none (cpu: 0.05)
pipeline:
  methods: []
  ablations: []
  references: []
  expert: false
  wm_conditions: [wrench, none]
