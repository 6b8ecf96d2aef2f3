# agmpc tuned for the realistic profile (docs/tuning.md), with the steering lag and rate
# bound in its model (F = tracking_realistic.yaml + steer_tau_s: 0.15,
# steer_rate_limit_radps: 1.0), in two stages:
#   strnav tune --controller agmpc --profile realistic --train lemniscate,square
#     --speeds 0.6,1.1,1.5 --params Q,R,Rdelta,dt,horizon --method nlopt:crs2 --budget 200
#     --seed 1 --config F
# then, from that point with the horizon and step of data/configs/tuned/mpc (60 x 0.077 s)
# and r[0] 10, the same command with --method nlopt:bobyqa. Used by
# `strnav bench tracking --tuned data/configs/tuned/mpc,data/configs/tuned/agmpc`.
# strnav controller configuration (strnav track --config)
controller: agmpc
horizon: 60
dt_s: 0.1089531989519142
q: [0.57945781176928834, 109.05163260896134, 10.206543152845525]
q_terminal_scale: 1
mpc_longitudinal_error: false
r: [6.915939873341955, 0.94922904998578939]
r_delta: [5.7022240729355911, 9.9751953459387011]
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
