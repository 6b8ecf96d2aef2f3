# Controller settings for the realistic profile (the B3 realistic rows and the demo),
# shared by the mpc, agmpc and agmpc_nlp controllers (the controller is chosen on the
# command line). From `strnav tune --controller mpc --profile realistic --train
# lemniscate,square --speeds 0.6,1.1,1.5 --params Q,R,Rdelta,dt,horizon --method
# nlopt:bobyqa --budget 200 --seed 1` (rounded to 4 digits), started from the earlier
# hand-tuned point (horizon 20, dt 0.2, q [2, 40, 1], r [0.2, 0.3], r_delta [2, 30]):
# better than that point for both QP controllers on the training and the held-out
# runs (see README, "Tuning a controller"), whereas A-GMPC's own tuned point is worse
# for the baseline on the held-out runs.
horizon: 21
dt_s: 0.1668
q: [1.013, 78.24, 0.7393]
r: [0.1529, 0.354]
r_delta: [9.272, 37.77]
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
