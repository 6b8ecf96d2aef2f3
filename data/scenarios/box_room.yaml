# A closed 10 m x 6 m room (inner walls at x = 0, x = 10, y = 0, y = 6; 2 m high) with
# the robot standing still inside; a 360 deg 2D LiDAR and a 16-ring 3D LiDAR, noise
# free. Used by the tests (analytic ranges).
name: box_room
duration_s: 1.0
seed: 3
start: {x_m: 4.0, y_m: 2.5, yaw_rad: 0.3}
world:
  boxes:
    - {center_m: [5.0, -0.1, 1.0], size_m: [10.4, 0.2, 2.0]}
    - {center_m: [5.0, 6.1, 1.0], size_m: [10.4, 0.2, 2.0]}
    - {center_m: [-0.1, 3.0, 1.0], size_m: [0.2, 6.4, 2.0]}
    - {center_m: [10.1, 3.0, 1.0], size_m: [0.2, 6.4, 2.0]}
sensors:
  lidar_2d:
    rate_hz: 10
    mount: {x_m: 0.5, y_m: 0.1, z_m: 0.4, yaw_deg: 10}
    fov_deg: 360
    resolution_deg: 1.0
    min_range_m: 0.05
    max_range_m: 30.0
    range_sigma_m: 0.0
  lidar_3d:
    rate_hz: 10
    mount: {x_m: 0.2, z_m: 0.8}
    rings: 16
    min_elevation_deg: -15
    max_elevation_deg: 15
    resolution_deg: 1.0
    max_range_m: 30.0
    range_sigma_m: 0.0
