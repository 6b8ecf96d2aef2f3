# LIO sequence (b): aggressive turns. After 1 s standing still, four figure-eights of
# full circles at 2.5 m/s with steer +-0.45 rad (radius 1.35 m, yaw rate 1.86 rad/s,
# lateral acceleration 4.6 m/s^2), then a straight run, in a walled yard with pillars
# and crates. Same sensors as lio_outdoor.yaml.
name: lio_turns
duration_s: 30
seed: 12
rate_hz: 200
# Kinematic plant with actuator lags: smooth accelerations, as a real drive has (the
# ideal profile's step changes of speed would be 400 m/s^2 spikes in one IMU sample).
profile:
  name: lio_smooth
  plant: {model: kinematic, wheelbase_scale: 1.0, steer_tau_s: 0.1,
          steer_rate_limit_radps: 2.0, speed_tau_s: 0.3, max_accel_mps2: 2.0}
  feedback: {source: truth}
vehicle: ../configs/vehicle.yaml
start: {x_m: 0.0, y_m: 0.0, yaw_rad: 0.0}
world:
  ground: true
  grid_cell_m: 2.0
  boxes:                               # yard walls, 20 m to each side
    - {center_m: [0.0, 20.0, 2.0], size_m: [40.0, 0.4, 4.0]}
    - {center_m: [0.0, -20.0, 2.0], size_m: [40.0, 0.4, 4.0]}
    - {center_m: [20.0, 0.0, 2.0], size_m: [0.4, 40.0, 4.0]}
    - {center_m: [-20.0, 0.0, 2.0], size_m: [0.4, 40.0, 4.0]}
    - {center_m: [8.0, 6.0, 0.6], size_m: [1.2, 1.2, 1.2], yaw_rad: 0.4}     # crates
    - {center_m: [-9.0, -5.0, 0.8], size_m: [2.0, 1.0, 1.6], yaw_rad: -0.3}
    - {center_m: [12.0, -10.0, 1.5], size_m: [3.0, 5.0, 3.0]}
  cylinders:                           # pillars
    - {x_m: 6.0, y_m: -6.0, radius_m: 0.4, height_m: 5.0}
    - {x_m: -6.0, y_m: 7.0, radius_m: 0.4, height_m: 5.0}
    - {x_m: -12.0, y_m: 12.0, radius_m: 0.5, height_m: 5.0}
    - {x_m: 14.0, y_m: 13.0, radius_m: 0.3, height_m: 3.0}
drive:
  - {t_s: 0.0, v_mps: 0.0, steer_rad: 0.0}
  - {t_s: 1.0, v_mps: 2.5, steer_rad: 0.45}           # a full left circle
  - {t_s: 4.3817, v_mps: 2.5, steer_rad: -0.45}       # a full right circle
  - {t_s: 7.7634, v_mps: 2.5, steer_rad: 0.45}
  - {t_s: 11.1451, v_mps: 2.5, steer_rad: -0.45}
  - {t_s: 14.5268, v_mps: 2.5, steer_rad: 0.45}
  - {t_s: 17.9085, v_mps: 2.5, steer_rad: -0.45}
  - {t_s: 21.2902, v_mps: 2.5, steer_rad: 0.45}
  - {t_s: 24.6719, v_mps: 2.5, steer_rad: -0.45}
  - {t_s: 28.0536, v_mps: 2.5, steer_rad: 0.0}        # straight east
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
