// Scenario files (data/scenarios/*.yaml): the world, the moving agents, the sensors,
// the vehicle profile, the start pose, the duration, the seed, an optional occupancy
// map, and a scripted drive, so that `strnav sim` can move the robot without a
// controller. Read strictly: an unknown key, a missing required key, a NaN, a value
// out of range (e.g. a negative rate) is a std::runtime_error "FILE:LINE: key 'K' ...".
//
// Keys (units in the names; angles of sensors in degrees, others in radians):
//   name: text                            (optional)
//   duration_s: 60                        required, > 0
//   seed: 1                               integer >= 0 (default 1); sensor seeds
//                                         derive from it (SensorSeed)
//   rate_hz: 200                          simulation step rate (default 200)
//   profile: ideal | realistic | {inline profile keys, see LoadProfile}
//   vehicle: path to a vehicle config     (optional, relative to this file)
//   start: {x_m, y_m, yaw_rad}            required
//   map: {path, height_m: 2.0, unknown_occupied: true}
//                                         an occupancy map (ROS map_server YAML,
//                                         relative to this file); its occupied
//                                         (and, by default, unknown) cells become
//                                         columns (strnav/vehicle/scene_from_grid.h)
//   world: {ground: true, grid_cell_m: 1.0,
//           boxes: [{center_m: [x, y, z], size_m: [x, y, z], yaw_rad, reflectivity}],
//           cylinders: [{x_m, y_m, radius_m, height_m, z_min_m, reflectivity}],
//           polygons: [{points_m: [[x, y], ...], height_m, z_min_m, reflectivity}]}
//   agents: [{shape: cylinder | box, radius_m, height_m (cylinder), size_m (box),
//             yaw_rad (box), reflectivity,
//             waypoints_m: [[x, y], ...], speed_mps, loop: true   (along waypoints)
//             | start_m: [x, y], velocity_mps: [vx, vy]}]       (constant velocity)
//   sensors: {ground_truth: {rate_hz},
//             encoders: {rate_hz, speed_sigma_mps, steer_sigma_rad},
//             imu: {rate_hz, mount, gyro_noise_density, gyro_random_walk,
//                   accel_noise_density, accel_random_walk},
//             lidar_2d | lidar_3d: {rate_hz, mount, rings, min_elevation_deg,
//                   max_elevation_deg, fov_deg, resolution_deg, min_range_m,
//                   max_range_m, range_sigma_m},
//             gps: {rate_hz, mount, position_sigma_m, altitude_sigma_m,
//                   origin_latitude_deg, origin_longitude_deg, origin_altitude_m}}
//             mount: {x_m, y_m, z_m, roll_deg, pitch_deg, yaw_deg}; a sensor
//             present in the file is enabled; absent: off
//   drive: [{t_s, v_mps, steer_rad}, ...] piecewise-constant commands, t_s strictly
//                                         increasing from >= 0
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "strnav/vehicle/simulator.h"

namespace strnav::vehicle {

struct DriveSegment {
  double t_s = 0.0;
  double v_mps = 0.0;
  double steer_rad = 0.0;
};

struct MapReference {
  std::string path;  ///< resolved (relative to the scenario file)
  double height_m = 2.0;
  bool unknown_occupied = true;
};

struct Scenario {
  std::string path;  ///< the file it was read from
  std::string name;
  double duration_s = 0.0;
  std::uint64_t seed = 1;
  SimulatorConfig sim;
  Pose2 start;
  Scene scene;  ///< static objects and agents; the map's columns are added by the caller
  std::optional<MapReference> map;
  std::vector<DriveSegment> drive;

  /// The scripted command at t_s: the last segment with t_s <= t (zero before the
  /// first).
  DriveSegment CommandAt(double t_s) const;
};

Scenario LoadScenario(const std::string& path);

}  // namespace strnav::vehicle
