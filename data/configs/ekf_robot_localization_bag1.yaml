# robot_localization's test_ekf_localization_node_bag1.test as a strnav EKF config
# (../shared/data/odom_imu/robot_localization/): same parameter names and values.
# The launch file's static transform base_link -> imu_link
# ("0 -0.3 0.52 -1.570796327 0 1.570796327": x y z yaw pitch roll) is imu0_mount.
frequency: 30
sensor_timeout: 0.1
two_d_mode: false
map_frame: map
odom_frame: odom
base_link_frame: base_link
world_frame: odom
odom0: /husky_velocity_controller/odom
odom0_config: [false, false, false, false, false, false, true, true, true, false, false, false, false, false, false]
odom0_differential: false
odom0_relative: false
imu0: /imu/data
imu0_config: [false, false, false, true, true, true, false, false, false, true, true, false, true, true, true]
imu0_differential: false
imu0_relative: false
imu0_remove_gravitational_acceleration: true
imu0_mount: [0.0, -0.3, 0.52, 1.570796327, 0.0, -1.570796327]
# Diagonal (the launch file's 15x15 matrices have zeros elsewhere).
process_noise_covariance: [0.05, 0.05, 0.06, 0.03, 0.03, 0.06, 0.025, 0.025, 0.04, 0.01, 0.01, 0.02, 0.01, 0.01, 0.015]
initial_estimate_covariance: [1e-9, 1e-9, 1e-9, 1e-9, 1e-9, 1e-9, 1e-9, 1e-9, 1e-9, 1e-9, 1e-9, 1e-9, 1e-9, 1e-9, 1e-9]
