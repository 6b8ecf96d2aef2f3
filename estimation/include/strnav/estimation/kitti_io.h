// KITTI odometry pose files (Geiger et al. 2012): one pose per line, 12 numbers, the
// row-major 3x4 matrix [R | t] of T_world_camera (the left camera in the first frame),
// and the sequence's times.txt (one time in seconds per line).
#pragma once

#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "strnav/estimation/tum_io.h"

namespace strnav::estimation {

/// Reads a KITTI pose file. Throws std::runtime_error naming the file and line for a
/// missing file, a line without exactly 12 numbers, a non-finite value, a translation
/// beyond kMaxPoseCoordinate_m, or a rotation block that is not a rotation
/// (|R^T R - I| > 1e-3 or det R < 0); rotations are re-orthonormalized.
std::vector<Eigen::Isometry3d> ReadKittiPoses(const std::string& path);

/// Reads a KITTI times file (one number per line, not decreasing, within kMaxPoseTime_s);
/// errors name the file and line.
std::vector<double> ReadKittiTimes(const std::string& path);

/// Writes a KITTI pose file atomically. Throws std::runtime_error naming the path.
void WriteKittiPoses(const std::string& path, const std::vector<Eigen::Isometry3d>& poses);

/// Poses as a stamped trajectory: times from `times_s` when given (same length, else
/// std::invalid_argument), else the index (0, 1, 2, ...).
std::vector<StampedPose> ToStamped(const std::vector<Eigen::Isometry3d>& poses,
                                   const std::vector<double>& times_s = {});

/// The pose of a stamped pose as an isometry.
Eigen::Isometry3d ToIsometry(const StampedPose& p);
StampedPose FromIsometry(double t_s, const Eigen::Isometry3d& T);

}  // namespace strnav::estimation
