# Seconds-scale runs for the test suite; the physics and sensors are the default ones.
base: cpu
render:
  width: 320
  height: 240
