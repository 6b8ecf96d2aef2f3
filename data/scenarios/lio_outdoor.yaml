# LIO sequence (a): a 60 s drive round a city block, 2 m/s, among buildings and trees,
# with the 16-ring 3D LiDAR at 10 Hz and a 200 Hz IMU. It starts with 1 s standing still
# (the LIO initialises gravity there). Loop: east along y = 0, north along x = 34, west
# along y = 24, south along x = -4; quarter turns of radius 4 m (steer = atan(0.65 / 4)).
# Recorded by `strnav sim --scenario data/scenarios/lio_outdoor.yaml --record F.bag`
# (tests and `strnav bench estimation` generate it into a temporary folder).
name: lio_outdoor
duration_s: 60
seed: 11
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
  boxes:                               # buildings
    - {center_m: [15.0, 12.0, 4.0], size_m: [20.0, 10.0, 8.0]}    # inside the block
    - {center_m: [15.0, -11.0, 5.0], size_m: [30.0, 6.0, 10.0], yaw_rad: 0.05}
    - {center_m: [15.0, 35.0, 3.0], size_m: [26.0, 6.0, 6.0]}
    - {center_m: [-15.0, 12.0, 4.0], size_m: [6.0, 20.0, 8.0]}
    - {center_m: [45.0, 12.0, 6.0], size_m: [6.0, 18.0, 12.0], yaw_rad: -0.08}
    - {center_m: [6.0, 3.2, 0.75], size_m: [4.0, 1.8, 1.5]}       # a parked car
  polygons:                            # an L-shaped block to the north-east
    - {points_m: [[38.0, 28.0], [48.0, 28.0], [48.0, 40.0], [44.0, 40.0], [44.0, 32.0],
                  [38.0, 32.0]], height_m: 7.0}
  cylinders:                           # trees (trunks) and a lamp post
    - {x_m: 5.0, y_m: -3.0, radius_m: 0.25, height_m: 4.0}
    - {x_m: 13.0, y_m: -3.0, radius_m: 0.3, height_m: 4.0}
    - {x_m: 21.0, y_m: -3.2, radius_m: 0.25, height_m: 4.0}
    - {x_m: 29.0, y_m: -3.0, radius_m: 0.3, height_m: 4.0}
    - {x_m: 37.5, y_m: 8.0, radius_m: 0.25, height_m: 4.0}
    - {x_m: 37.0, y_m: 16.0, radius_m: 0.3, height_m: 4.0}
    - {x_m: 26.0, y_m: 27.5, radius_m: 0.25, height_m: 4.0}
    - {x_m: 14.0, y_m: 27.0, radius_m: 0.3, height_m: 4.0}
    - {x_m: 2.0, y_m: 27.2, radius_m: 0.25, height_m: 4.0}
    - {x_m: -7.5, y_m: 16.0, radius_m: 0.3, height_m: 4.0}
    - {x_m: -7.0, y_m: 8.0, radius_m: 0.25, height_m: 4.0}
    - {x_m: 30.0, y_m: 4.0, radius_m: 0.1, height_m: 5.0}
drive:
  - {t_s: 0.0, v_mps: 0.0, steer_rad: 0.0}
  - {t_s: 1.0, v_mps: 2.0, steer_rad: 0.0}            # east along y = 0
  - {t_s: 16.0, v_mps: 2.0, steer_rad: 0.161756}      # left turn, R = 4 m
  - {t_s: 19.141593, v_mps: 2.0, steer_rad: 0.0}      # north along x = 34
  - {t_s: 27.141593, v_mps: 2.0, steer_rad: 0.161756}
  - {t_s: 30.283185, v_mps: 2.0, steer_rad: 0.0}      # west along y = 24
  - {t_s: 45.283185, v_mps: 2.0, steer_rad: 0.161756}
  - {t_s: 48.424778, v_mps: 2.0, steer_rad: 0.0}      # south along x = -4
  - {t_s: 56.424778, v_mps: 2.0, steer_rad: 0.161756}
  - {t_s: 59.566371, v_mps: 2.0, steer_rad: 0.0}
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
