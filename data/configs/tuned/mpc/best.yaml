# mpc tuned for the realistic profile (docs/tuning.md), in two stages:
#   strnav tune --controller mpc --profile realistic --train lemniscate,square
#     --speeds 0.6,1.1,1.5 --params Q,R,Rdelta,dt,horizon --method nlopt:crs2 --budget 200
#     --seed 1
# then the same command with --method nlopt:bobyqa and --config the CRS2 point, both on
# data/configs/tune_space.yaml. Used by
# `strnav bench tracking --tuned data/configs/tuned/mpc,data/configs/tuned/agmpc`.
# strnav controller configuration (strnav track --config)
controller: mpc
horizon: 60
dt_s: 0.078822621534955187
q: [2, 30.027039590235312, 4.9506776870037434]
q_terminal_scale: 1
mpc_longitudinal_error: false
r: [14.484152726760868, 0.010088724654821841]
r_delta: [49.273407370953258, 93.141652362924432]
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
