base: cpu
bench:
  seed_base: 300000
