# The LIO with wheel odometry (`strnav eval lio --bag B --config data/configs/lio_wheel.yaml`,
# the bag's /odom; `strnav bench estimation`'s `wheel` runs). The keys of LioOptions
# (estimation/lio.h); the others keep their defaults.
# - wheel_speed_sigma_mps: the wheel's speed and the non-holonomic constraint observe the
#   motion along a featureless corridor, which neither the LiDAR nor (for long) the IMU does.
# - marginal_prior + imu_tilt: roll and pitch from the IMU alone, carried scan to scan as
#   an iterated EKF's. The LiDAR's tilt is relative to a map built from the estimates, whose
#   ground bends; with the along-track acceleration known from the wheel, the
#   accelerometer sees the tilt against gravity (the bias random walk is slower than
#   those bends). docs/estimation.md, LIO.
wheel_speed_sigma_mps: 0.05
marginal_prior: true
imu_tilt: true
