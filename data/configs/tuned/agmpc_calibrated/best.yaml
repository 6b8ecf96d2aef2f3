# agmpc with the online steering calibration (steer_calibration_s: 20, docs/control.md),
# tuned with the same effort as data/configs/tuned/mpc_calibrated: from
# F = data/configs/tuned/agmpc/best.yaml + steer_calibration_s: 20,
#   strnav tune --controller agmpc --config F --params Q,R,Rdelta --method nlopt:bobyqa
#     --budget 100 --threads 1 --seed 1
# (docs/tuning.md). Used by
# `strnav bench tracking --tuned data/configs/tuned/mpc,data/configs/tuned/agmpc_calibrated`.
controller: agmpc
horizon: 60
dt_s: 0.1089531989519142
q: [0.48053546535757052, 164.65738957986639, 183.76737028332082]
q_terminal_scale: 1
mpc_longitudinal_error: false
r: [5.2059284051736521, 0.87495374094451739]
r_delta: [27.81669031889372, 74.833578403483003]
max_accel_mps2: 0
max_turn_rate_rate: 0
steer_rate_limit_radps: 1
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
steer_tau_s: 0.14999999999999999
speed_tau_s: 0
curvature_input: false
max_lateral_accel_mps2: 0
steer_calibration_s: 20
steer_calibration_window_s: 0.5
