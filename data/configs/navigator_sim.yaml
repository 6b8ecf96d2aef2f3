# The navigator config of strnav's simulated robot (strnav_sim_node's default mission):
# `strnav_sim_node --print-navigator-config` writes it (ctest ros_navigator_config checks it).
speed_mps: 1
margin_m: 0.3
pose_source: localizer
vehicle:
  wheelbase_m: 0.65
  max_steer_rad: 0.52
  max_speed_mps: 2
  half_width_m: 0.45
  control_rate_hz: 30
  mpc_horizon: 20
controller:
  controller: agmpc
  horizon: 20
  dt_s: 0.2
  q: [2, 40, 1]
  q_terminal_scale: 1
  mpc_longitudinal_error: false
  r: [0.2, 0.3]
  r_delta: [2, 30]
  max_accel_mps2: 0
  max_turn_rate_rate: 0
  steer_rate_limit_radps: 0
  reference_input: feasible
  nlp_warm_start: primal_dual
  solver: "active_set"
  time_budget_s: 0.025
  wall_clock_budget: true
  delay_compensation: true
  delay_s: 0.1
  indexing: time
  discretization: exact
  slip_coefficient_s2pm: 0.03125
  steer_tau_s: 0
  speed_tau_s: 0
  curvature_input: false
  max_lateral_accel_mps2: 0
  steer_calibration_s: 0
  steer_calibration_window_s: 0.5
  stop_decel_mps2: 1
  max_omega_radps: 0
localizer:
  odom_speed_sigma_mps: 0.05
  odom_yaw_rate_sigma_radps: 0.05
  nonholonomic_sigma_mps: 0.02
  imu_yaw_rate_sigma_radps: 0.01
  scan_odometry: true
  scan_odometry_every: 2
  scan_odometry_sigma_mps: 0.05
  scan_odometry_sigma_radps: 0.05
  gate_sigmas: 5
  map_period_s: 0.2
  lost_after_s: 1
  min_range_m: 0.1
  max_range_m: 25
  beam_stride: 1
