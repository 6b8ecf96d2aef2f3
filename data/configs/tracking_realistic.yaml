# Controller settings for the realistic profile (B3 realistic rows), shared by the
# mpc, agmpc and agmpc_nlp controllers (the controller is chosen on the command
# line). Hand-tuned with one grid for both MPCs (prediction step, Q, R, R_delta;
# 36 points, mean cross-track RMSE over lemniscate and square at 0.6, 1.1 and
# 1.5 m/s); the same grid point won for both. `strnav tune` searches further.
horizon: 20
dt_s: 0.15
q: [2, 40, 5]
r: [0.2, 3]
r_delta: [2, 10]
delay_compensation: true   # the profile's 0.1 s command delay, predicted over
delay_s: 0.1
