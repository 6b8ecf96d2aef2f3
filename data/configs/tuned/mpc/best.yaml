# `strnav tune --controller mpc --profile realistic --train lemniscate,square --speeds 0.6,1.1,1.5
#   --params Q,R,Rdelta,dt,horizon --method nlopt:bobyqa --budget 200 --seed 1` (session 6): the
# same tuning effort for both QP controllers, for `strnav bench tracking --tuned
# data/configs/tuned/mpc,data/configs/tuned/agmpc` (README, B3).
# strnav controller configuration (strnav track --config)
controller: mpc
horizon: 20
dt_s: 0.17844395036080041
q: [2, 44.907618834358125, 0.94752012339759784]
q_terminal_scale: 1
mpc_longitudinal_error: false
r: [3.5314600266785057, 0.31262990035375182]
r_delta: [4.3362724301707294, 24.613396936275091]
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
