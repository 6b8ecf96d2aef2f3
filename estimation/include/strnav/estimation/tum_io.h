// TUM trajectory files: one pose per line, `t x y z qx qy qz qw`, '#' comments.
// (Sturm et al. 2012, the TUM RGB-D benchmark format.)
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

/// Reads a TUM file. Throws std::runtime_error naming the file and line for a
/// missing file, a line without 8 numbers, a non-finite value, a quaternion far from
/// unit norm (|q| outside [0.9, 1.1]; others are normalized), or time going backwards.
std::vector<StampedPose> ReadTum(const std::string& path);

/// Writes a TUM file atomically (to a temporary name, then renamed): a failure
/// leaves no half-written file. Throws std::runtime_error naming the path.
void WriteTum(const std::string& path, const std::vector<StampedPose>& poses);

}  // namespace strnav::estimation
