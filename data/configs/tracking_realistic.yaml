# Controller settings for the realistic profile (the B3 realistic rows and the demo),
# shared by the mpc, agmpc and agmpc_nlp controllers (the controller is chosen on the
# command line). Hand-tuned with the same 90-point grid for each MPC (prediction step
# 0.125-0.2 s, Q, R, R_delta; objective: mean cross-track RMSE over lemniscate and
# square at 0.6, 1.1 and 1.5 m/s with delay compensation; the baseline with
# mpc_longitudinal_error: true): the same point won for both. `strnav tune` searches
# further; data/configs/tuned/ holds each QP controller's config tuned with the same
# budget (the comparison at equal tuning effort, docs/tuning.md).
horizon: 20
dt_s: 0.2
q: [2, 40, 1]
r: [0.2, 0.3]
r_delta: [2, 30]
delay_compensation: true   # the profile's 0.1 s command delay, predicted over
delay_s: 0.1
# The plant's steady-state tyre slip, m l_f / (L C_r) = 50 * 0.341 / (0.683 * 800)
# (vehicle::SteadyStateSlipCoefficient of the realistic profile): the same knowledge
# for both MPCs. 0 gives the paper's slip-free models.
slip_coefficient_s2pm: 0.03125
# The cost's reference input bounded to the feasible turn rate (the sampled omega_r of
# a square corner is ~8 rad/s), as the mpc baseline's reference steering is bounded by
# the steering bound (ControllerConfig::reference_input).
reference_input: feasible
