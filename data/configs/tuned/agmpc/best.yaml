# The best (by the tuning objective) of session 6's seed-1 tunings of agmpc on the realistic
# profile (README, "Tuning a controller"): the steering lag and rate bound in the model
# (`--config` = tracking_realistic.yaml + steer_tau_s: 0.15, steer_rate_limit_radps: 1.0),
# `strnav tune --controller agmpc --profile realistic --train lemniscate,square --speeds 0.6,1.1,1.5
#   --params Q,R,Rdelta,dt,horizon --method nlopt:crs2 --budget 200 --seed 1 --config F`. For
# `strnav bench tracking --tuned data/configs/tuned/mpc,data/configs/tuned/agmpc` (README, B3).
# strnav controller configuration (strnav track --config)
controller: agmpc
horizon: 34
dt_s: 0.12018635274657179
q: [0.24550910276604454, 137.07008546853217, 11.779998224509001]
q_terminal_scale: 1
mpc_longitudinal_error: false
r: [0.68357965628702611, 1.0794434274537197]
r_delta: [500, 9.8030284255961213]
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
