# LIO sequence (d): a degenerate stretch in the open. A flat field with a yard behind
# the start (a building, a shed, trees, and two buildings turned 0.5 rad to face the
# route on either side of it, x <= 5 m) and two such buildings ahead (x >= 106 m): from
# base x ~ 50 m to x ~ 62 m nothing but the ground is within the LiDAR's 50 m, so the
# motion in the plane and the yaw are unobservable from the LiDAR for about 6 s. The
# turned faces observe x, y and yaw up to that stretch and after it (faces square to the
# route would observe only x and yaw, and leave the lateral position unobserved for the
# last ~20 s). Speed changes and gentle curves in the field (the drive's speeds are
# capped at the vehicle's 2 m/s). After 1 s standing still at x = -5. Same sensors as
# lio_outdoor.yaml. In the tests (Lio.OpenFieldHoldsThroughItsFeaturelessStretch) and
# `bench estimation` (docs/estimation.md, LIO).
name: lio_open_field
duration_s: 46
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
    - {center_m: [-22.0, 0.0, 5.0], size_m: [8.0, 30.0, 10.0]}     # behind the start
    - {center_m: [-12.0, -2.0, 1.5], size_m: [6.0, 3.0, 3.0], yaw_rad: 0.2}  # a shed
    # Turned to face the route (inner front corners at x = -5, y = +-6 and x = 116,
    # y = 8 / -4).
    - {center_m: [-3.72, 16.69, 5.0], size_m: [8.0, 20.0, 10.0], yaw_rad: -0.5}
    - {center_m: [-3.72, -16.69, 5.0], size_m: [8.0, 20.0, 10.0], yaw_rad: 0.5}
    - {center_m: [114.72, 18.69, 5.0], size_m: [8.0, 20.0, 10.0], yaw_rad: 0.5}
    - {center_m: [114.72, -14.69, 5.0], size_m: [8.0, 20.0, 10.0], yaw_rad: -0.5}
  cylinders:                           # trees near the start
    - {x_m: -2.0, y_m: 4.0, radius_m: 0.3, height_m: 5.0}
    - {x_m: -4.0, y_m: -4.0, radius_m: 0.25, height_m: 4.0}
    - {x_m: -7.0, y_m: 3.0, radius_m: 0.3, height_m: 5.0}
    - {x_m: -10.0, y_m: -6.0, radius_m: 0.3, height_m: 5.0}
drive:
  - {t_s: 0.0, v_mps: 0.0, steer_rad: 0.0}
  - {t_s: 1.0, v_mps: 1.0, steer_rad: 0.0}
  - {t_s: 5.0, v_mps: 2.5, steer_rad: 0.0}
  - {t_s: 14.0, v_mps: 2.5, steer_rad: 0.04}
  - {t_s: 18.0, v_mps: 1.5, steer_rad: -0.04}
  - {t_s: 24.0, v_mps: 3.0, steer_rad: 0.0}
  - {t_s: 34.0, v_mps: 2.0, steer_rad: 0.0}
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
