# The best of session 6's seed-1 tunings of mpc on the realistic profile (README, "Tuning a
# controller"): `strnav tune --controller mpc --profile realistic --train lemniscate,square
#   --speeds 0.6,1.1,1.5 --params Q,R,Rdelta,dt,horizon --method nlopt:crs2 --budget 200 --seed 1`
# on data/configs/tune_space.yaml. For `strnav bench tracking --tuned
# data/configs/tuned/mpc,data/configs/tuned/agmpc` (README, B3).
# strnav controller configuration (strnav track --config)
controller: mpc
horizon: 60
dt_s: 0.077401722444740195
q: [2, 11.206482474853594, 1.807508524039295]
q_terminal_scale: 1
mpc_longitudinal_error: false
r: [2.6044137332956261, 0.010000000000000004]
r_delta: [500, 61.995966967228306]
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
