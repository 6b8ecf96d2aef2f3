# LIO sequence (c): a degenerate stretch. A 100 m corridor (walls at y = +-2.75, 3 m
# high, x = 0..100) open at both ends, with a building and posts beyond each end. Along
# the corridor only the ground and two parallel walls are seen: in its middle the ends
# are out of the LiDAR's 50 m range and the motion along x is unobservable from the
# LiDAR. The speed changes (1, 2.5, 1.5, 3, 1, 2 m/s) defeat a constant-velocity model.
# After 1 s standing still at x = -5. Same sensors as lio_outdoor.yaml.
name: lio_corridor
duration_s: 54
seed: 13
rate_hz: 200
# Kinematic plant with actuator lags: smooth accelerations, as a real drive has (the
# ideal profile's step changes of speed would be 400 m/s^2 spikes in one IMU sample).
profile:
  name: lio_smooth
  plant: {model: kinematic, wheelbase_scale: 1.0, steer_tau_s: 0.1,
          steer_rate_limit_radps: 2.0, speed_tau_s: 0.3, max_accel_mps2: 2.0}
  feedback: {source: truth}
vehicle: ../configs/vehicle.yaml
start: {x_m: -5.0, y_m: 0.0, yaw_rad: 0.0}
world:
  ground: true
  grid_cell_m: 2.0
  boxes:
    - {center_m: [50.0, 2.75, 1.5], size_m: [100.0, 0.5, 3.0]}
    - {center_m: [50.0, -2.75, 1.5], size_m: [100.0, 0.5, 3.0]}
    - {center_m: [-22.0, 0.0, 5.0], size_m: [8.0, 30.0, 10.0]}     # buildings past the ends
    - {center_m: [122.0, 0.0, 5.0], size_m: [8.0, 30.0, 10.0]}
  cylinders:
    - {x_m: -9.0, y_m: 6.0, radius_m: 0.3, height_m: 4.0}
    - {x_m: -9.0, y_m: -6.0, radius_m: 0.3, height_m: 4.0}
    - {x_m: 109.0, y_m: 6.0, radius_m: 0.3, height_m: 4.0}
    - {x_m: 109.0, y_m: -6.0, radius_m: 0.3, height_m: 4.0}
drive:
  - {t_s: 0.0, v_mps: 0.0, steer_rad: 0.0}
  - {t_s: 1.0, v_mps: 1.0, steer_rad: 0.0}
  - {t_s: 5.0, v_mps: 2.5, steer_rad: 0.0}
  - {t_s: 17.0, v_mps: 1.5, steer_rad: 0.0}
  - {t_s: 27.0, v_mps: 3.0, steer_rad: 0.0}
  - {t_s: 37.0, v_mps: 1.0, steer_rad: 0.0}
  - {t_s: 47.0, v_mps: 2.0, steer_rad: 0.0}
sensors:
  # Wheel odometry (/odom) for the LIO's optional wheel factor (every sensor draws from
  # its own random stream, so the others' messages do not depend on it).
  encoders: {rate_hz: 50, speed_sigma_mps: 0.01, steer_sigma_rad: 0.002}
  ground_truth: {rate_hz: 100}
  imu:
    rate_hz: 200
    mount: {x_m: 0.2, y_m: 0.0, z_m: 0.3}
    gyro_noise_density: 1.7e-4
    gyro_random_walk: 2.0e-5
    accel_noise_density: 2.0e-3
    accel_random_walk: 3.0e-3
  lidar_3d:
    rate_hz: 10
    mount: {x_m: 0.3, z_m: 0.8}
    rings: 16
    min_elevation_deg: -15
    max_elevation_deg: 15
    resolution_deg: 0.4
    min_range_m: 0.3
    max_range_m: 50.0
    range_sigma_m: 0.02
