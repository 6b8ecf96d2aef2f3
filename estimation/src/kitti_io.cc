#include "strnav/estimation/kitti_io.h"

#include <iomanip>
#include <sstream>
#include <stdexcept>

#include "strnav/common/atomic_file.h"
#include "strnav/common/text_lines.h"

namespace strnav::estimation {

std::vector<Eigen::Isometry3d> ReadKittiPoses(const std::string& path) {
  text::LineReader r(path, text::ReadFileText(path));
  std::vector<Eigen::Isometry3d> poses;
  static const char* kNames[12] = {"r11", "r12", "r13", "tx",  "r21", "r22",
                                   "r23", "ty",  "r31", "r32", "r33", "tz"};
  while (r.Next()) {
    r.ExpectTokens(12, "row-major 3x4 [R | t]");
    Eigen::Matrix<double, 3, 4> M;
    for (int k = 0; k < 12; ++k) M(k / 4, k % 4) = r.Number(static_cast<size_t>(k), kNames[k]);
    const Eigen::Matrix3d R = M.leftCols<3>();
    if ((R.transpose() * R - Eigen::Matrix3d::Identity()).norm() > 1e-3 || R.determinant() < 0)
      r.Fail("the 3x3 block is not a rotation");
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = Eigen::Quaterniond(R).normalized().toRotationMatrix();
    T.translation() = M.col(3);
    StampedPose p;
    p.position = T.translation();
    if (const std::string why = PoseProblem(p); !why.empty()) r.Fail(why);
    poses.push_back(T);
  }
  return poses;
}

std::vector<double> ReadKittiTimes(const std::string& path) {
  text::LineReader r(path, text::ReadFileText(path));
  std::vector<double> times;
  while (r.Next()) {
    r.ExpectTokens(1, "one time in seconds");
    const double t = r.Number(0, "time");
    StampedPose p;
    p.t_s = t;
    if (const std::string why = PoseProblem(p); !why.empty()) r.Fail(why);
    if (!times.empty() && t < times.back()) r.Fail("time goes backwards");
    times.push_back(t);
  }
  return times;
}

void WriteKittiPoses(const std::string& path, const std::vector<Eigen::Isometry3d>& poses) {
  std::ostringstream out;
  out << std::setprecision(9) << std::scientific;
  for (const Eigen::Isometry3d& T : poses) {
    for (int row = 0; row < 3; ++row) {
      for (int col = 0; col < 4; ++col) out << (row + col ? " " : "") << T.matrix()(row, col);
    }
    out << '\n';
  }
  WriteFileAtomic(path, out.str());
}

Eigen::Isometry3d ToIsometry(const StampedPose& p) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = p.orientation.normalized().toRotationMatrix();
  T.translation() = p.position;
  return T;
}

StampedPose FromIsometry(double t_s, const Eigen::Isometry3d& T) {
  StampedPose p;
  p.t_s = t_s;
  p.position = T.translation();
  p.orientation = Eigen::Quaterniond(T.linear()).normalized();
  return p;
}

std::vector<StampedPose> ToStamped(const std::vector<Eigen::Isometry3d>& poses,
                                   const std::vector<double>& times_s) {
  if (!times_s.empty() && times_s.size() != poses.size()) {
    throw std::invalid_argument("ToStamped: " + std::to_string(poses.size()) + " poses but " +
                                std::to_string(times_s.size()) + " times");
  }
  std::vector<StampedPose> out;
  out.reserve(poses.size());
  for (size_t i = 0; i < poses.size(); ++i) {
    out.push_back(FromIsometry(times_s.empty() ? static_cast<double>(i) : times_s[i], poses[i]));
  }
  return out;
}

}  // namespace strnav::estimation
