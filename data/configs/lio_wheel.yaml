# The LIO with wheel odometry (`strnav eval lio --bag B --config data/configs/lio_wheel.yaml`,
# the bag's /odom; `strnav bench estimation`'s `wheel` runs). The keys of LioOptions
# (estimation/lio.h); the others keep their defaults.
# - wheel_speed_sigma_mps: the wheel's speed and the non-holonomic constraint observe the
#   motion along a featureless corridor, which neither the LiDAR nor (for long) the IMU does.
# - marginal_prior + imu_tilt: roll and pitch from the IMU alone, carried scan to scan as
#   an iterated EKF's. The LiDAR's tilt is relative to a map built from the estimates, whose
#   ground bends (5-15 mrad in the corridor); with the along-track acceleration known from
#   the wheel, the accelerometer sees the tilt against gravity (the bias random walk is
#   slower than those bends). Drift over the noise seeds 13, 1-7 (session 12's defaults
#   for the rest): corridor median 0.11 %, worst 0.25 % (the wheel factor alone, with the
#   default window: 0.22 %, 0.39 %); open field 0.10 %, 0.25 %; README, LIO.
wheel_speed_sigma_mps: 0.05
marginal_prior: true
imu_tilt: true
