# A 60 s scripted drive round the road loop of the demo map (data/maps/demo.yaml),
# anticlockwise on the lane centre lines (x = 13 and 47, y = 9 and 31), 1.5 m/s,
# quarter turns of radius 3 m (steer = atan(0.65 / 3)). The ideal profile keeps the
# open-loop drive on the lanes (the realistic one needs a controller). A test checks
# that the footprint stays in free space (tests/vehicle/scene_from_grid_test.cc).
name: demo_drive
duration_s: 60
seed: 7
rate_hz: 200
profile: ideal
vehicle: ../configs/vehicle.yaml
start: {x_m: 16.0, y_m: 9.0, yaw_rad: 0.0}
map: {path: ../maps/demo.yaml, height_m: 2.0}
world:
  ground: true
  grid_cell_m: 1.0
  cylinders:                       # traffic cones by the lanes
    - {x_m: 20.0, y_m: 6.4, radius_m: 0.15, height_m: 0.5, reflectivity: 0.9}
    - {x_m: 40.0, y_m: 11.6, radius_m: 0.15, height_m: 0.5, reflectivity: 0.9}
    - {x_m: 49.6, y_m: 16.0, radius_m: 0.15, height_m: 0.5, reflectivity: 0.9}
  boxes:                           # a crate by the east lane
    - {center_m: [49.3, 20.0, 0.5], size_m: [1.0, 2.0, 1.0], yaw_rad: 0.2}
  polygons:                        # a kiosk by the north lane
    - {points_m: [[25.0, 32.8], [27.0, 33.2], [25.5, 33.8]], height_m: 2.5}
agents:
  - shape: cylinder                # a pedestrian pacing the south kerb
    radius_m: 0.3
    height_m: 1.7
    waypoints_m: [[22.0, 6.6], [34.0, 6.6]]
    speed_mps: 1.0
    loop: true
  - shape: box                     # a slow cart on the east lane, stops at the end
    size_m: [0.9, 1.8, 1.2]
    waypoints_m: [[45.2, 14.0], [45.2, 26.0]]
    speed_mps: 0.8
    loop: false
  - shape: cylinder                # a walker crossing west along the north kerb
    radius_m: 0.3
    height_m: 1.8
    start_m: [30.0, 33.2]
    velocity_mps: [-0.5, 0.0]
sensors:
  ground_truth: {rate_hz: 100}
  encoders: {rate_hz: 50, speed_sigma_mps: 0.01, steer_sigma_rad: 0.002}
  imu:
    rate_hz: 200
    mount: {x_m: 0.2, y_m: 0.0, z_m: 0.3}
    gyro_noise_density: 1.7e-4
    gyro_random_walk: 2.0e-5
    accel_noise_density: 2.0e-3
    accel_random_walk: 3.0e-3
  lidar_2d:
    rate_hz: 10
    mount: {x_m: 0.5, z_m: 0.35}
    fov_deg: 270
    resolution_deg: 0.5
    min_range_m: 0.1
    max_range_m: 30.0
    range_sigma_m: 0.01
  lidar_3d:
    rate_hz: 10
    mount: {x_m: 0.2, z_m: 0.8}
    rings: 16
    min_elevation_deg: -15
    max_elevation_deg: 15
    resolution_deg: 0.4
    min_range_m: 0.3
    max_range_m: 50.0
    range_sigma_m: 0.02
  gps: {rate_hz: 5, mount: {z_m: 0.9}, position_sigma_m: 0.5, altitude_sigma_m: 1.0}
drive:
  - {t_s: 0.0, v_mps: 1.5, steer_rad: 0.0}           # east along y = 9
  - {t_s: 18.666667, v_mps: 1.5, steer_rad: 0.213369} # left turn, R = 3 m
  - {t_s: 21.808259, v_mps: 1.5, steer_rad: 0.0}     # north along x = 47
  - {t_s: 32.474926, v_mps: 1.5, steer_rad: 0.213369}
  - {t_s: 35.616519, v_mps: 1.5, steer_rad: 0.0}     # west along y = 31
  - {t_s: 54.283185, v_mps: 1.5, steer_rad: 0.213369}
  - {t_s: 57.424778, v_mps: 1.5, steer_rad: 0.0}     # south along x = 13
