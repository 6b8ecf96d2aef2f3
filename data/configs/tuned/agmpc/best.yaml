# The best of session 6's seed-1 tunings of agmpc on the realistic profile (README, "Tuning a
# controller"; on the search space before its session-6 widening, where CRS2 found no better
# point): `strnav tune --controller agmpc --profile realistic --train lemniscate,square --speeds 0.6,1.1,1.5
#   --params Q,R,Rdelta,dt,horizon --method nlopt:bobyqa --budget 200 --seed 1`. For `strnav
# bench tracking --tuned data/configs/tuned/mpc,data/configs/tuned/agmpc` (README, B3).
# strnav controller configuration (strnav track --config)
controller: agmpc
horizon: 31
dt_s: 0.20068002112012323
q: [0.54870849114703268, 65.809440532691667, 0.92389113529333855]
q_terminal_scale: 1
mpc_longitudinal_error: false
r: [0.17208507341930065, 0.25752374511554543]
r_delta: [7.0547361184924648, 35.0679727980744]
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
