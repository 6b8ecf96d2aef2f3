# Default vehicle (docs/benchmarks.md, "Default vehicle and loop").
wheelbase_m: 0.65       # L, rear to front axle
max_steer_rad: 0.52     # |delta| bound
max_speed_mps: 2.0      # |v| bound
half_width_m: 0.45      # D_s: vehicle centre to body boundary (obstacle inflation, Eq. 1)
control_rate_hz: 30.0   # control loop
mpc_horizon: 20         # steps
