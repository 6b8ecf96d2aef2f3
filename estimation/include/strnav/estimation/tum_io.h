// Trajectory files: TUM (Sturm et al. 2012, the TUM RGB-D benchmark format: one pose per
// line, `t x y z qx qy qz qw`, '#' comments) and EuRoC's ground-truth CSV (Burri et al.
// 2016, "The EuRoC micro aerial vehicle datasets": `#timestamp [ns], p_x, p_y, p_z, q_w,
// q_x, q_y, q_z[, more columns]`, comma separated).
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace strnav::estimation {

struct StampedPose {
  double t_s = 0.0;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();  ///< unit
};

/// The largest coordinate (m) and time (s, absolute: 1e10 s is the year 2286) a trajectory
/// file, log or bag of poses may hold.
inline constexpr double kMaxPoseCoordinate_m = 1e7;
inline constexpr double kMaxPoseTime_s = 1e10;

/// "" when a pose's time and position are finite and within the bounds above, else what is
/// wrong ("x 1e+300 m is not within +-1e+07 m").
std::string PoseProblem(const StampedPose& p);

/// Reads a TUM file. Throws std::runtime_error naming the file and line for a
/// missing file, a line without 8 numbers, a non-finite value, a time or coordinate
/// beyond PoseProblem's bounds, a quaternion far from unit norm (|q| outside [0.9, 1.1];
/// others are normalized), or time going backwards.
std::vector<StampedPose> ReadTum(const std::string& path);

/// Reads EuRoC's state_groundtruth_estimate0/data.csv (or vicon0/data.csv): per line the
/// time in integer nanoseconds, the position (m) and the quaternion w, x, y, z; further
/// columns (velocities, biases) are ignored, '#' lines skipped. Throws
/// std::runtime_error "path:line: what" as ReadTum does, and for a timestamp that is not
/// a non-negative integer.
std::vector<StampedPose> ReadEurocCsv(const std::string& path);

/// Writes a TUM file atomically (to a temporary name, then renamed): a failure
/// leaves no half-written file. Throws std::runtime_error naming the path.
void WriteTum(const std::string& path, const std::vector<StampedPose>& poses);

}  // namespace strnav::estimation
