# The ideal simulation profile: the exact kinematic bicycle, no actuator dynamics,
# no delay, the true pose fed back (docs/benchmarks.md, B3). Speed and steering
# take a command within one step: a speed step dv is an acceleration dv / dt over that
# step, which the simulated IMU reads (300 m/s^2 for 0 -> 1.5 m/s at 200 Hz).
name: ideal
plant:
  model: kinematic
  wheelbase_scale: 1.0
feedback:
  source: truth
