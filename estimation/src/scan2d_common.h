// Pieces shared by the 2D scan matchers (scan_matching.cc, scan_to_map.cc) and their
// runners over CARMEN logs (internal to estimation/).
#pragma once

#include <cmath>

#include <ceres/sized_cost_function.h>
#include <Eigen/Core>
#include <Eigen/Geometry>

#include "strnav/estimation/carmen.h"
#include "strnav/estimation/tum_io.h"
#include "strnav/optimization/se2.h"

namespace strnav::estimation::internal {

/// The key of the 2D grid cell (ix, iy): ix in the high 32 bits, the low 32 bits of iy
/// below. Shifted as unsigned: shifting a negative ix left is undefined behaviour in C++17.
inline long long CellKey(long long ix, long long iy) {
  return static_cast<long long>((static_cast<unsigned long long>(ix) << 32) ^
                                (static_cast<unsigned long long>(iy) & 0xffffffffULL));
}

inline double WrapAngle(double a) { return std::atan2(std::sin(a), std::cos(a)); }

inline opt::SE2 ToSE2(const Pose2D& p) { return opt::SE2(p.x_m, p.y_m, p.theta_rad); }

/// A planar pose as a TUM pose (z = 0, yaw about z).
inline StampedPose ToStampedPose(double t_s, const opt::SE2& T) {
  StampedPose p;
  p.t_s = t_s;
  p.position = Eigen::Vector3d(T.x(), T.y(), 0.0);
  p.orientation = Eigen::Quaterniond(Eigen::AngleAxisd(T.angle(), Eigen::Vector3d::UnitZ()));
  return p;
}

/// The prior on a prediction x0 of [x, y, theta]: diag(w) (x - x0), the heading
/// difference wrapped to (-pi, pi].
class Se2PriorCost final : public ceres::SizedCostFunction<3, 3> {
 public:
  Se2PriorCost(const Eigen::Vector3d& x0, const Eigen::Vector3d& w) : x0_(x0), w_(w) {}
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    residuals[0] = w_[0] * (parameters[0][0] - x0_[0]);
    residuals[1] = w_[1] * (parameters[0][1] - x0_[1]);
    residuals[2] = w_[2] * WrapAngle(parameters[0][2] - x0_[2]);
    if (jacobians != nullptr && jacobians[0] != nullptr) {
      for (int i = 0; i < 9; ++i) jacobians[0][i] = 0.0;
      for (int i = 0; i < 3; ++i) jacobians[0][4 * i] = w_[i];
    }
    return true;
  }

 private:
  Eigen::Vector3d x0_, w_;
};

}  // namespace strnav::estimation::internal
