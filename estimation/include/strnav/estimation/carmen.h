// CARMEN robot logs (the Freiburg SLAM benchmark's .clf files, plain or bzip2) and
// the benchmark's .relations files (Kuemmerle et al. 2009, "On measuring the
// accuracy of SLAM algorithms", Autonomous Robots 27(4)).
//
// Log lines are whitespace separated; the two messages read here are
//   ODOM x y theta tv rv accel ipc_timestamp ipc_hostname logger_timestamp
//   FLASER n r1..rn x y theta odom_x odom_y odom_theta ipc_timestamp ipc_hostname
//          logger_timestamp
// Other message types (PARAM, RAWLASER*, ROBOTLASER*, ...) are counted, not read.
#pragma once

#include <map>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "strnav/estimation/tum_io.h"

namespace strnav::estimation {

/// A planar pose (x, y, heading) in the log's odometry frame.
struct Pose2D {
  double x_m = 0.0;
  double y_m = 0.0;
  double theta_rad = 0.0;
};

/// One ODOM line.
struct CarmenOdometry {
  Pose2D pose;
  double tv_mps = 0.0;    ///< translational velocity
  double rv_radps = 0.0;  ///< rotational velocity
  double accel_mps2 = 0.0;
  double ipc_timestamp_s = 0.0;
  double logger_timestamp_s = 0.0;
};

/// One FLASER line: a front laser scan and the odometry pose it was taken at.
/// Beam k points at angle_min_rad + k * angle_increment_rad in the laser frame.
/// The beams span 180 degrees from -90: n even (180, 360) gives an increment of
/// pi / n, n odd (181, 361) an increment of pi / (n - 1), as CARMEN's readers do.
/// Ranges at or above the sensor's maximum mean no return (the log does not store
/// the maximum: 81.91 m in mit-csail; the user filters them).
struct CarmenLaserScan {
  double angle_min_rad = 0.0;
  double angle_increment_rad = 0.0;
  std::vector<double> ranges_m;
  Pose2D laser_pose;  ///< pose of the laser in the odometry frame (x y theta)
  Pose2D odom_pose;   ///< pose of the robot in the odometry frame (odom_x ...)
  double ipc_timestamp_s = 0.0;
  double logger_timestamp_s = 0.0;
};

struct CarmenLog {
  std::vector<CarmenOdometry> odometry;        ///< in file order
  std::vector<CarmenLaserScan> scans;          ///< in file order
  std::map<std::string, long> other_messages;  ///< message type -> lines not read
};

/// Reads a CARMEN log (plain or bzip2, detected by its content). Throws
/// std::runtime_error naming the file and line for a missing file, a truncated or
/// corrupt bzip2 stream, an ODOM/FLASER line with the wrong number of fields
/// (a truncated last line is one), a non-numeric or non-finite field (named), or a
/// log without any ODOM and FLASER line.
CarmenLog ReadCarmenLog(const std::string& path);

/// The raw odometry of a log as a trajectory: the robot pose (odom_x, odom_y,
/// odom_theta) of each FLASER line at its ipc_timestamp (the times the relations
/// refer to), z = 0.
std::vector<StampedPose> ScanOdometryTrajectory(const CarmenLog& log);

/// One line of a .relations file `t1 t2 x y z roll pitch yaw`: the motion from the
/// pose at t1 to the pose at t2, in the frame of t1 (T_1_2 = Rz(yaw) Ry(pitch)
/// Rx(roll), translation (x, y, z)).
struct Relation {
  double t1_s = 0.0;
  double t2_s = 0.0;
  Eigen::Isometry3d T_1_2 = Eigen::Isometry3d::Identity();
  int line = 0;  ///< line in the file, for messages
};

/// Reads a .relations file. Throws std::runtime_error naming the file and line for a
/// line without 8 numbers, a non-finite value, a time or displacement beyond
/// kMaxPoseTime_s / kMaxPoseCoordinate_m (tum_io.h) or an angle beyond 4 pi, and for a
/// file without relations.
std::vector<Relation> ReadRelations(const std::string& path);

}  // namespace strnav::estimation
