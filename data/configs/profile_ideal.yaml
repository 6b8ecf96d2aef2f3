# The ideal simulation profile: the exact kinematic bicycle, no actuator dynamics,
# no delay, the true pose fed back (../shared/BENCHMARKS.md, B3).
name: ideal
plant:
  model: kinematic
  wheelbase_scale: 1.0
feedback:
  source: truth
