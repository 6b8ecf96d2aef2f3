// What strnav_node and strnav_sim_node exchange beyond the standard sensor topics, in
// standard ROS 1 messages (no message of strnav's own): the map, paths and the
// reference, the obstacles the navigator is told of, and the navigator's record of
// each control tick with its events. One encoding and one decoding of each, here.
//
//   /map                  nav_msgs/OccupancyGrid     -1 unknown, 0 free, 100 occupied
//   /obstacles            sensor_msgs/PointCloud2    fields x, y, z, vx, vy, radius
//                                                    (float32, map frame, m and m/s)
//   /strnav/reference     nav_msgs/Path              each pose stamped with its time
//   /strnav/tick          diagnostic_msgs/DiagnosticArray  stamped at the tick: status[0]
//                         the tick (mode, leg, command, pose, reference revision, solve
//                         time), status[1..] its events in order
//
// Times on the wire are ROS times; strnav's own are seconds from an origin (a ROS time
// held as integer nanoseconds: stamps of 1e9 s and more kept in a double lose 1e-7 s).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <diagnostic_msgs/DiagnosticArray.h>
#include <nav_msgs/OccupancyGrid.h>
#include <nav_msgs/Path.h>
#include <sensor_msgs/PointCloud2.h>

#include "strnav/navigation/navigator.h"

namespace strnav::ros_node {

/// The rotation about z by `yaw` (rad) as a ROS quaternion (the planar poses' one).
geometry_msgs::Quaternion YawQuaternion(double yaw);

/// The grid as map_server publishes it (frame `frame`, stamped `stamp`).
nav_msgs::OccupancyGrid ToRos(const planning::OccupancyGrid& grid, const std::string& frame,
                              const ros::Time& stamp);
/// A grid from the message: values >= 65 occupied, 0..19 free, others (and -1) unknown
/// (map_server's thresholds 0.65 and 0.196). Throws std::runtime_error naming the field
/// for a size or resolution out of range, data of the wrong length, a non-finite origin.
planning::OccupancyGrid FromRos(const nav_msgs::OccupancyGrid& m);

/// A polyline (z = 0, the heading of each segment) as a Path in `frame`, stamped `stamp`.
nav_msgs::Path ToPath(const std::vector<Eigen::Vector2d>& points, const std::string& frame,
                      const ros::Time& stamp);
std::vector<Eigen::Vector2d> FromPath(const nav_msgs::Path& m);
/// The reference as a Path, each pose stamped with its sample's time: origin + t_s.
nav_msgs::Path ToPath(const vehicle::ReferenceTrajectory& ref, const std::string& frame,
                      const ros::Time& stamp, const ros::Time& origin);
/// The reference back from such a Path: positions, headings and times (t_s = stamp -
/// origin); arc length, speed and yaw rate from consecutive poses. Throws
/// std::runtime_error for a non-finite value or times that go backwards.
vehicle::ReferenceTrajectory ReferenceFromPath(const nav_msgs::Path& m, const ros::Time& origin);

/// The obstacles as a point cloud (fields x, y, z, vx, vy, radius).
sensor_msgs::PointCloud2 ToRos(const std::vector<navigation::Obstacle>& obstacles,
                               const std::string& frame, const ros::Time& stamp);
/// Throws std::runtime_error for missing fields, short data, non-finite values or a
/// radius outside (0, 100] m.
std::vector<navigation::Obstacle> ObstaclesFromRos(const sensor_msgs::PointCloud2& m);

/// The record of one tick: the output, the reference revision, the stamp.
struct TickRecord {
  ros::Time stamp;
  navigation::TickOutput out;  ///< events: kind, t, leg, from, to, text, distance (no paths)
  long reference_revision = 0;
};
diagnostic_msgs::DiagnosticArray ToRos(const TickRecord& r);
/// Throws std::runtime_error naming the key for a record that is not one.
TickRecord FromRos(const diagnostic_msgs::DiagnosticArray& m);

/// The event kind and mode names back to the enums (ToString's inverse); nullopt for an
/// unknown name.
std::optional<navigation::EventKind> EventKindOf(const std::string& name);
std::optional<navigation::Mode> ModeOf(const std::string& name);

}  // namespace strnav::ros_node
