# The mpc baseline with the online steering calibration (steer_calibration_s: 20),
# tuned with the same effort as data/configs/tuned/agmpc_calibrated: from
# F = data/configs/tuned/mpc/best.yaml + steer_calibration_s: 20,
#   strnav tune --controller mpc --config F --params Q,R,Rdelta --method nlopt:bobyqa
#     --budget 100 --threads 1 --seed 1
# Its held-out error is above that of data/configs/tuned/mpc, which remains the
# baseline's tuned config; this file keeps the calibrated comparison reproducible.
controller: mpc
horizon: 60
dt_s: 0.078822621534955187
q: [2, 29.228382613209341, 4.4643253810617489]
q_terminal_scale: 1
mpc_longitudinal_error: false
r: [12.439110660357402, 0.057953113125671189]
r_delta: [1.3552917508537425, 89.658808697875997]
max_accel_mps2: 0
max_turn_rate_rate: 0
steer_rate_limit_radps: 0
reference_input: feasible
nlp_warm_start: primal_dual
solver: active_set
time_budget_s: 0.025000000000000001
wall_clock_budget: false
delay_compensation: true
delay_s: 0.10000000000000001
indexing: time
discretization: exact
stop_decel_mps2: 1
max_omega_radps: 0
slip_coefficient_s2pm: 0.03125
steer_tau_s: 0
speed_tau_s: 0
curvature_input: false
max_lateral_accel_mps2: 0
steer_calibration_s: 20
steer_calibration_window_s: 0.5
