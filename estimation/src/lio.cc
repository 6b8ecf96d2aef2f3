// LiDAR-inertial odometry: see lio.h.
#include "strnav/estimation/lio.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <deque>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <tuple>
#include <vector>

#include <ceres/ceres.h>
#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

#include "point_residuals.h"
#include "strnav/common/parallel_for.h"
#include "strnav/estimation/kitti_io.h"
#include "strnav/estimation/metrics.h"
#include "strnav/estimation/voxel_map.h"
#include "strnav/optimization/lie_manifolds.h"

namespace strnav::estimation {
namespace {

using opt::SE3;
using opt::SO3;

constexpr int kPose = 7;
// The prior on the previous position when its attitude is free (prior_rotation_sigma_rad):
// held to a tenth of a millimetre (the map was built with it).
constexpr double kHeldPositionSigmaM = 1e-4;

// ---- Ceres costs -----------------------------------------------------------------

// The rotation of a pose parameter block (SE3Manifold's layout: t, then q as x y z w).
template <typename T>
Eigen::Quaternion<T> BlockRotation(const T* pose) {
  return Eigen::Quaternion<T>(pose[6], pose[3], pose[4], pose[5]);
}

// 2 vec(e) with the sign that makes e's w positive: the rotation vector of e to first
// order (the attitude error of the priors and the tie below).
template <typename T>
Eigen::Matrix<T, 3, 1> SmallRotation(const Eigen::Quaternion<T>& e) {
  return (e.w() < T(0.0) ? T(-2.0) : T(2.0)) * e.vec();
}

// (x - x0) / sigma on an N-vector block.
template <int N>
class VectorPrior {
 public:
  VectorPrior(const Eigen::Matrix<double, N, 1>& x0, const Eigen::Matrix<double, N, 1>& sigma)
      : x0_(x0), inv_sigma_(sigma.cwiseInverse()) {}
  template <typename T>
  bool operator()(const T* x, T* r) const {
    for (int k = 0; k < N; ++k) r[k] = (x[k] - T(x0_[k])) * T(inv_sigma_[k]);
    return true;
  }

 private:
  Eigen::Matrix<double, N, 1> x0_, inv_sigma_;
};

// The constant-velocity prior of lidar_only on a pose block: (t - t0) / sigma_t and
// 2 vec(q0^-1 q) / sigma_r (the rotation angle to first order).
class PosePrior {
 public:
  PosePrior(const SE3& pose, double sigma_t, double sigma_r)
      : t0_(pose.translation()),
        q0_inv_(pose.rotation().quaternion().conjugate()),
        it_(1.0 / sigma_t),
        ir_(1.0 / sigma_r) {}
  template <typename T>
  bool operator()(const T* x, T* r) const {
    for (int k = 0; k < 3; ++k) r[k] = (x[k] - T(t0_[k])) * T(it_);
    const Eigen::Matrix<T, 3, 1> e =
        SmallRotation(Eigen::Quaternion<T>(q0_inv_.cast<T>() * BlockRotation(x)));
    for (int k = 0; k < 3; ++k) r[3 + k] = e[k] * T(ir_);
    return true;
  }

 private:
  Eigen::Vector3d t0_;
  Eigen::Quaterniond q0_inv_;
  double it_, ir_;
};

// The base's velocity in its own frame from the IMU state (lio.h): v_B = R_IB^T (R_WI^T v_W
// + w_I x p_IB), with lever = w_I x p_IB and R_base_imu = R_IB^T.
template <typename T>
Eigen::Matrix<T, 3, 1> BaseVelocity(const T* pose, const T* v, const Eigen::Vector3d& lever,
                                    const Eigen::Matrix3d& R_base_imu) {
  using Vec3 = Eigen::Matrix<T, 3, 1>;
  const Eigen::Quaternion<T> q = BlockRotation(pose).normalized();
  const Vec3 v_imu = q.conjugate() * Eigen::Map<const Vec3>(v) + lever.cast<T>();
  return R_base_imu.cast<T>() * v_imu;
}

// The wheel-odometry velocity factor on (pose_j, v_j) (lio.h).
class WheelSpeedFactor {
 public:
  WheelSpeedFactor(double speed, const Eigen::Vector3d& omega_imu, const SE3& T_imu_base,
                   double sigma_speed, double sigma_lateral)
      : speed_(speed),
        lever_(omega_imu.cross(T_imu_base.translation())),
        R_base_imu_(T_imu_base.rotation().Matrix().transpose()),
        inv_sigma_(1.0 / sigma_speed, 1.0 / sigma_lateral, 1.0 / sigma_lateral) {}
  template <typename T>
  bool operator()(const T* pose, const T* v, T* r) const {
    Eigen::Matrix<T, 3, 1> e = BaseVelocity(pose, v, lever_, R_base_imu_);
    e.x() -= T(speed_);
    for (int k = 0; k < 3; ++k) r[k] = e[k] * T(inv_sigma_[k]);
    return true;
  }

 private:
  double speed_;
  Eigen::Vector3d lever_;  ///< w_I x p_IB
  Eigen::Matrix3d R_base_imu_;
  Eigen::Vector3d inv_sigma_;
};

// The vertical non-holonomic constraint on (pose_j, v_j) without the wheel speed (lio.h;
// Dissanayake et al., IEEE T-RA 17(5), 2001: a land vehicle's velocity has no component
// along its vertical axis).
class VerticalVelocityFactor {
 public:
  VerticalVelocityFactor(const Eigen::Vector3d& omega_imu, const SE3& T_imu_base, double sigma)
      : lever_(omega_imu.cross(T_imu_base.translation())),
        R_base_imu_(T_imu_base.rotation().Matrix().transpose()),
        inv_sigma_(1.0 / sigma) {}
  template <typename T>
  bool operator()(const T* pose, const T* v, T* r) const {
    r[0] = BaseVelocity(pose, v, lever_, R_base_imu_).z() * T(inv_sigma_);
    return true;
  }

 private:
  Eigen::Vector3d lever_;  ///< w_I x p_IB
  Eigen::Matrix3d R_base_imu_;
  double inv_sigma_;
};

// The marginal prior on a state (pose, v, b) (lio.h): r = S dx with S^T S the carried
// information and dx = (R0^T (t - t0), 2 vec(q0^-1 q), v - v0, b - b0), SE3Manifold's
// tangent (rho; phi) and the vectors' to first order at the prior's state.
class MarginalPrior {
 public:
  MarginalPrior(const NavState& x0, const Eigen::Matrix<double, 15, 15>& sqrt_information)
      : t0_(x0.pose.translation()),
        q0_inv_(x0.pose.rotation().quaternion().conjugate()),
        v0_(x0.velocity),
        S_(sqrt_information) {
    b0_ << x0.bias.gyro, x0.bias.accel;
  }
  template <typename T>
  bool operator()(const T* pose, const T* v, const T* b, T* r) const {
    using Vec3 = Eigen::Matrix<T, 3, 1>;
    Eigen::Matrix<T, 15, 1> dx;
    const Vec3 dt = Eigen::Map<const Vec3>(pose) - t0_.cast<T>();
    dx.template head<3>() = q0_inv_.cast<T>() * dt;
    dx.template segment<3>(3) =
        SmallRotation(Eigen::Quaternion<T>(q0_inv_.cast<T>() * BlockRotation(pose).normalized()));
    dx.template segment<3>(6) = Eigen::Map<const Vec3>(v) - v0_.cast<T>();
    for (int k = 0; k < 6; ++k) dx[9 + k] = b[k] - T(b0_[k]);
    Eigen::Map<Eigen::Matrix<T, 15, 1>> out(r);
    out = S_.cast<T>() * dx;
    return true;
  }

 private:
  Eigen::Vector3d t0_;
  Eigen::Quaterniond q0_inv_;
  Eigen::Vector3d v0_;
  Eigen::Matrix<double, 6, 1> b0_;
  Eigen::Matrix<double, 15, 15> S_;
};

// The LiDAR's copy of pose_j tied to it in the directions the scan observes (lio.h):
// r = W dx, dx = (R_l^T (t_j - t_l), 2 vec(q_l^-1 q_j)) (SE3Manifold's tangent to first
// order), W = U U^T / kTieSigma for the observed directions U (zero rows elsewhere: there
// pose_j is the other factors'). W is the runner's, updated at every re-association.
class PoseTie {
 public:
  explicit PoseTie(const Eigen::Matrix<double, 6, 6>* W) : W_(W) {}
  template <typename T>
  bool operator()(const T* pose_l, const T* pose_j, T* r) const {
    using Vec3 = Eigen::Matrix<T, 3, 1>;
    const Eigen::Quaternion<T> ql = BlockRotation(pose_l).normalized();
    const Eigen::Quaternion<T> qj = BlockRotation(pose_j).normalized();
    Eigen::Matrix<T, 6, 1> dx;
    dx.template head<3>() =
        ql.conjugate() * (Eigen::Map<const Vec3>(pose_j) - Eigen::Map<const Vec3>(pose_l));
    dx.template tail<3>() = SmallRotation(Eigen::Quaternion<T>(ql.conjugate() * qj));
    Eigen::Map<Eigen::Matrix<T, 6, 1>> out(r);
    out = W_->cast<T>() * dx;
    return true;
  }

 private:
  const Eigen::Matrix<double, 6, 6>* W_;
};
constexpr double kTieSigma = 1e-5;

// ---- the window's marginalization (lio.h) ------------------------------------------

using Matrix15 = Eigen::Matrix<double, 15, 15>;
using Matrix30 = Eigen::Matrix<double, 30, 30>;

// The window's parameter blocks (poses as SE3Manifold blocks), set from states i and j.
struct WindowBlocks {
  double pose_i[kPose], pose_j[kPose], v_i[3], v_j[3], b_i[6], b_j[6];
  void Set(const NavState& i, const NavState& j) {
    opt::SE3PoseToParameters(i.pose, pose_i);
    opt::SE3PoseToParameters(j.pose, pose_j);
    for (int k = 0; k < 3; ++k) {
      v_i[k] = i.velocity[k];
      v_j[k] = j.velocity[k];
      b_i[k] = i.bias.gyro[k];
      b_i[k + 3] = i.bias.accel[k];
      b_j[k] = j.bias.gyro[k];
      b_j[k + 3] = j.bias.accel[k];
    }
  }
};

// The blocks' offsets in the window's 30-vector tangent (poses 6, the others 3 or 6).
constexpr int kAtPoseI = 0, kAtVI = 6, kAtBI = 9, kAtPoseJ = 15, kAtVJ = 21, kAtBJ = 24;
const std::vector<int> kImuTermOffsets = {kAtPoseI, kAtVI, kAtBI, kAtPoseJ, kAtVJ, kAtBJ};
const std::vector<int> kBiasWalkOffsets = {kAtBI, kAtBJ};
const std::vector<int> kVelocityJOffsets = {kAtPoseJ, kAtVJ};

// One residual block of the window for its Gauss-Newton information: the cost, its
// parameter blocks (their current values) and each block's offset in the window's
// 30-vector tangent (the kAt* above).
struct WindowTerm {
  const ceres::CostFunction* cost = nullptr;
  std::vector<const double*> blocks;
  std::vector<int> offsets;
};

// Adds J^T J of one term into H: the Jacobians in the tangent (a 7-parameter block is an
// SE3Manifold pose: d/d xi = d/d x * PlusJacobian; the others are vectors).
void AddTermInformation(const WindowTerm& term, Matrix30* H) {
  const std::vector<int32_t>& sizes = term.cost->parameter_block_sizes();
  const int m = term.cost->num_residuals();
  std::vector<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> J(
      sizes.size());
  std::vector<double*> jac(sizes.size());
  for (size_t b = 0; b < sizes.size(); ++b) {
    J[b].resize(m, sizes[b]);
    jac[b] = J[b].data();
  }
  Eigen::VectorXd r(m);
  if (!term.cost->Evaluate(term.blocks.data(), r.data(), jac.data())) {
    throw std::runtime_error("RunLio: a window factor failed to evaluate at the solution");
  }
  const opt::SE3Manifold se3;
  std::vector<Eigen::MatrixXd> Jt(sizes.size());
  for (size_t b = 0; b < sizes.size(); ++b) {
    if (sizes[b] == kPose) {
      Eigen::Matrix<double, kPose, 6, Eigen::RowMajor> plus;
      se3.PlusJacobian(term.blocks[b], plus.data());
      Jt[b] = J[b] * plus;
    } else {
      Jt[b] = J[b];
    }
  }
  for (size_t a = 0; a < sizes.size(); ++a) {
    for (size_t b = 0; b < sizes.size(); ++b) {
      H->block(term.offsets[a], term.offsets[b], Jt[a].cols(), Jt[b].cols()) +=
          Jt[a].transpose() * Jt[b];
    }
  }
}

// The information of state j with state i marginalized out (the Schur complement of
// H_ii: Lambda_j = H_jj - H_ji H_ii^-1 H_ij), symmetrized.
Matrix15 MarginalizeStateI(const Matrix30& H) {
  const Eigen::LLT<Matrix15> A(H.topLeftCorner<15, 15>());
  if (A.info() != Eigen::Success) {
    throw std::runtime_error(
        "RunLio: the window's information on the previous state is not positive definite");
  }
  const Matrix15 M = H.bottomRightCorner<15, 15>() -
                     H.bottomLeftCorner<15, 15>() * A.solve(H.topRightCorner<15, 15>());
  return 0.5 * (M + M.transpose());
}

// The window's terms for the information: the prior's (prior_information on state i),
// the other factors', the LiDAR's on pose_j (6 x 6; the degenerate directions already
// dropped by the caller); then state i marginalized.
Matrix15 CarriedInformation(const Matrix15& prior_information, const std::vector<WindowTerm>& terms,
                            const Eigen::Matrix<double, 6, 6>& lidar_information) {
  Matrix30 H = Matrix30::Zero();
  H.topLeftCorner<15, 15>() = prior_information;
  for (const WindowTerm& t : terms) AddTermInformation(t, &H);
  H.block<6, 6>(kAtPoseJ, kAtPoseJ) += lidar_information;
  return MarginalizeStateI(H);
}

// S with S^T S = information (the upper Cholesky factor), for MarginalPrior.
Matrix15 SqrtInformation(const Matrix15& information) {
  const Eigen::LLT<Matrix15> llt(information);
  if (llt.info() != Eigen::Success) {
    throw std::runtime_error("RunLio: the carried information is not positive definite");
  }
  return llt.matrixU();
}

// ---- degeneracy-aware update (Zhang, Kaess & Singh, ICRA 2016) ----------------------

// The pose's update restricted to the span of the orthonormal columns of U (6 x r, in
// SE3Manifold's tangent, body frame (rho; phi)): x [+] d = x * Exp(U d). With U the
// eigenvectors of the LiDAR information whose eigenvalues pass the threshold, this is
// Zhang et al.'s solution remapping done inside the solve (their Sec. IV: the update is
// kept in the well-conditioned subspace and the prediction is kept in the degenerate
// one; here the prediction is the IMU's, and since the other states are solved with the
// pose so constrained, the velocity and the biases see no scan there either).
class SubspaceSE3Manifold final : public ceres::Manifold {
 public:
  explicit SubspaceSE3Manifold(Eigen::Matrix<double, 6, Eigen::Dynamic> U) : U_(std::move(U)) {}
  int AmbientSize() const override { return kPose; }
  int TangentSize() const override { return static_cast<int>(U_.cols()); }
  bool Plus(const double* x, const double* delta, double* x_plus_delta) const override {
    const Eigen::Matrix<double, 6, 1> d = U_ * Eigen::Map<const Eigen::VectorXd>(delta, U_.cols());
    return se3_.Plus(x, d.data(), x_plus_delta);
  }
  bool PlusJacobian(const double* x, double* jacobian) const override {
    Eigen::Matrix<double, kPose, 6, Eigen::RowMajor> full;
    if (!se3_.PlusJacobian(x, full.data())) return false;
    Eigen::Map<Eigen::Matrix<double, kPose, Eigen::Dynamic, Eigen::RowMajor>>(
        jacobian, kPose, U_.cols()) = full * U_;
    return true;
  }
  bool Minus(const double* y, const double* x, double* y_minus_x) const override {
    Eigen::Matrix<double, 6, 1> full;
    if (!se3_.Minus(y, x, full.data())) return false;
    Eigen::Map<Eigen::VectorXd>(y_minus_x, U_.cols()) = U_.transpose() * full;
    return true;
  }
  bool MinusJacobian(const double* x, double* jacobian) const override {
    Eigen::Matrix<double, 6, kPose, Eigen::RowMajor> full;
    if (!se3_.MinusJacobian(x, full.data())) return false;
    Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, kPose, Eigen::RowMajor>>(
        jacobian, U_.cols(), kPose) = U_.transpose() * full;
    return true;
  }

 private:
  Eigen::Matrix<double, 6, Eigen::Dynamic> U_;
  opt::SE3Manifold se3_;
};

// ---- helpers -----------------------------------------------------------------------

// A pose at a time (for deskewing).
struct TimedPose {
  double t_s = 0.0;
  SE3 pose;
};

// The samples a, b of a non-empty time-sorted series (member t_s) around t and the
// fraction of t between them, for linear interpolation; beyond the ends a = b = the end.
template <typename Series, typename Sample = typename Series::value_type>
std::tuple<const Sample&, const Sample&, double> Bracket(const Series& v, double t) {
  if (t <= v.front().t_s) return {v.front(), v.front(), 0.0};
  if (t >= v.back().t_s) return {v.back(), v.back(), 0.0};
  const auto it =
      std::upper_bound(v.begin(), v.end(), t, [](double x, const Sample& p) { return x < p.t_s; });
  const Sample& a = *(it - 1);
  return {a, *it, (t - a.t_s) / std::max(it->t_s - a.t_s, 1e-12)};
}

// The pose at t interpolated between the recorded ones (held beyond the ends).
SE3 PoseAt(const std::vector<TimedPose>& poses, double t) {
  const auto [a, b, s] = Bracket(poses, t);
  const Eigen::Quaterniond q =
      a.pose.rotation().quaternion().slerp(s, b.pose.rotation().quaternion());
  return SE3(q, (1.0 - s) * a.pose.translation() + s * b.pose.translation());
}

// The plane of one point's neighbours (lio.h step 4) as its residual's correspondence
// (A = n^T / sigma, q = the neighbours' mean); false when it is not one. w is the point
// and sensor the LiDAR's origin, both in the world frame.
bool FitPlane(const VoxelHashMap3& map, const Eigen::Vector3d& w, const Eigen::Vector3d& sensor,
              const LioOptions& o, std::vector<Eigen::Vector3d>* nbrs, std::vector<double>* d2,
              detail::PointMatch* m) {
  map.KNearest(w, o.plane_neighbors, o.max_plane_distance_m, nbrs, d2);
  if (static_cast<int>(nbrs->size()) < o.plane_neighbors) return false;
  detail::NeighbourPlane plane;
  if (!detail::FitNeighbourPlane(*nbrs, {o.min_plane_width_m, o.max_plane_thickness_m}, &plane)) {
    return false;
  }
  m->A.row(0) = plane.normal.transpose() / PointPlaneSigma(w - sensor, plane.normal, o);
  m->q = plane.mean;
  return true;
}

void Require(bool ok, const std::string& field, double value, const char* what) {
  if (!ok) {
    throw std::invalid_argument("LioOptions::" + field + " = " + std::to_string(value) + " " +
                                what);
  }
}

}  // namespace

double PointPlaneSigma(const Eigen::Vector3d& ray, const Eigen::Vector3d& normal,
                       const LioOptions& o) {
  const double d2 = ray.squaredNorm();
  const double c = normal.dot(ray);
  // |n x r|^2 = |r|^2 - (n . r)^2 for a unit normal: the ray's length times the sine of
  // its angle to the normal, squared.
  const double across2 = std::max(0.0, d2 - c * c);
  const double a = o.point_angular_sigma_rad;
  return std::sqrt(o.point_sigma_m * o.point_sigma_m + a * a * across2);
}

Eigen::Matrix<double, 6, 6> PointToPlaneInformation(const opt::SE3& T,
                                                    const std::vector<Eigen::Vector3d>& points,
                                                    const std::vector<Eigen::Vector3d>& normals,
                                                    double sigma_m,
                                                    const std::vector<double>& weights) {
  if (normals.size() != points.size() || (!weights.empty() && weights.size() != points.size())) {
    throw std::invalid_argument("PointToPlaneInformation: " + std::to_string(points.size()) +
                                " points, " + std::to_string(normals.size()) + " normals, " +
                                std::to_string(weights.size()) + " weights");
  }
  Require(sigma_m > 0.0 && std::isfinite(sigma_m), "point_sigma_m", sigma_m,
          "must be finite and > 0");
  const Eigen::Matrix3d R = T.rotation().Matrix();
  Eigen::Matrix<double, 6, 6> H = Eigen::Matrix<double, 6, 6>::Zero();
  for (size_t k = 0; k < points.size(); ++k) {
    // d r / d rho = n^T R / sigma; d r / d phi = -n^T R [p]x / sigma = (p x (R^T n))^T / sigma.
    const Eigen::Vector3d a = R.transpose() * normals[k] / sigma_m;
    Eigen::Matrix<double, 6, 1> J;
    J << a, points[k].cross(a);
    H.noalias() += (weights.empty() ? 1.0 : weights[k]) * J * J.transpose();
  }
  return H;
}

Eigen::Matrix<double, 6, Eigen::Dynamic> PoseDegeneracy::Observed() const {
  return eigenvectors.rightCols(6 - degenerate);
}

Eigen::Matrix<double, 6, 1> PoseDegeneracy::Remap(const Eigen::Matrix<double, 6, 1>& update) const {
  const Eigen::Matrix<double, 6, Eigen::Dynamic> U = Observed();
  return U * (U.transpose() * update);
}

PoseDegeneracy AnalyzePoseDegeneracy(const Eigen::Matrix<double, 6, 6>& information,
                                     double threshold) {
  if (!information.allFinite() || (information - information.transpose()).cwiseAbs().maxCoeff() >
                                      1e-9 * std::max(1.0, information.cwiseAbs().maxCoeff())) {
    throw std::invalid_argument(
        "AnalyzePoseDegeneracy: the information matrix is not finite and symmetric");
  }
  Require(threshold >= 0.0 && std::isfinite(threshold), "degeneracy_threshold", threshold,
          "must be finite and >= 0 (0: off)");
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>> eig(information);
  PoseDegeneracy d;
  d.eigenvalues = eig.eigenvalues();
  d.eigenvectors = eig.eigenvectors();
  while (threshold > 0.0 && d.degenerate < 6 && d.eigenvalues[d.degenerate] < threshold) {
    ++d.degenerate;
  }
  return d;
}

ceres::Manifold* NewSubspaceSE3Manifold(const Eigen::Matrix<double, 6, Eigen::Dynamic>& observed) {
  const Eigen::Index r = observed.cols();
  if (r < 1 || !observed.allFinite() ||
      !(observed.transpose() * observed).isApprox(Eigen::MatrixXd::Identity(r, r), 1e-9)) {
    throw std::invalid_argument(
        "NewSubspaceSE3Manifold: need 1 to 6 finite orthonormal columns, got " + std::to_string(r));
  }
  return new SubspaceSE3Manifold(observed);
}

ceres::CostFunction* MakeVerticalVelocityFactor(const Eigen::Vector3d& omega_imu,
                                                const SE3& T_imu_base, double sigma_mps) {
  if (!(sigma_mps > 0.0) || !std::isfinite(sigma_mps) || !omega_imu.allFinite() ||
      !T_imu_base.translation().allFinite() ||
      !T_imu_base.rotation().quaternion().coeffs().allFinite()) {
    throw std::invalid_argument(
        "MakeVerticalVelocityFactor: need a finite rate and mount and sigma_mps > 0, got "
        "sigma_mps = " +
        std::to_string(sigma_mps));
  }
  return new ceres::AutoDiffCostFunction<VerticalVelocityFactor, 1, kPose, 3>(
      new VerticalVelocityFactor(omega_imu, T_imu_base, sigma_mps));
}

namespace {

// The information of the scan's active correspondences at T, each weighted by the
// robust loss's rho' at its residual (the weight of iteratively reweighted least squares).
Eigen::Matrix<double, 6, 6> ScanInformation(const std::vector<Eigen::Vector3d>& source,
                                            const std::vector<detail::PointMatch>& matches,
                                            const SE3& T, const ceres::LossFunction* loss) {
  std::vector<Eigen::Vector3d> points, normals;
  std::vector<double> weights;
  for (size_t k = 0; k < source.size(); ++k) {
    const detail::PointMatch& m = matches[k];
    if (!m.active) continue;
    const double e = m.A.row(0).dot(T * source[k] - m.q);
    double rho[3] = {e * e, 1.0, 0.0};
    if (loss != nullptr) loss->Evaluate(e * e, rho);
    points.push_back(source[k]);
    normals.push_back(m.A.row(0).transpose());  // n / sigma_k: already whitened
    weights.push_back(rho[1]);
  }
  return PointToPlaneInformation(T, points, normals, 1.0, weights);
}

// The inputs as the runner keeps them.
struct ImuSample {
  double t_s = 0.0;
  Eigen::Vector3d gyro_radps = Eigen::Vector3d::Zero();
  Eigen::Vector3d accel_mps2 = Eigen::Vector3d::Zero();  // specific force
};
struct WheelSample {
  double t_s = 0.0;
  double speed_mps = 0.0;  // forward speed of the base (signed)
};
struct Sweep {
  double t_s = 0.0;                     // stamp (the sweep's first point)
  std::vector<Eigen::Vector3f> points;  // in the LiDAR frame at their own time
  std::vector<float> time_s;            // per point, offset from t_s
};

// The finite points of a cloud.
Sweep ToSweep(const msg::PointCloud& cloud) {
  Sweep s;
  s.t_s = cloud.header.stamp_s;
  s.points.reserve(cloud.points.size());
  s.time_s.reserve(cloud.points.size());
  for (const msg::CloudPoint& p : cloud.points) {
    const Eigen::Vector3f v(p.x_m, p.y_m, p.z_m);
    if (!v.allFinite() || !std::isfinite(p.time_s)) continue;  // no return
    s.points.push_back(v);
    s.time_s.push_back(p.time_s);
  }
  return s;
}

// The time of a sweep's last point.
double EndTime(const Sweep& scan) {
  double t_end = scan.t_s;
  for (float dt : scan.time_s) t_end = std::max(t_end, scan.t_s + dt);
  return t_end;
}

// Samples older than `keep` (a sample in force after it) are dropped in batches, so that
// a long run keeps a bounded buffer at amortized O(1) per sample.
constexpr size_t kStaleBatch = 4096;
template <typename Sample>
void DropBefore(std::deque<Sample>* series, double keep_s) {
  auto it = std::upper_bound(series->begin(), series->end(), keep_s,
                             [](double v, const Sample& x) { return v < x.t_s; });
  if (it != series->begin()) --it;  // the sample in force at keep_s stays
  const auto stale = static_cast<size_t>(it - series->begin());
  if (stale >= kStaleBatch) series->erase(series->begin(), it);
}

}  // namespace

// The odometry's state between scans.
class LioOdometry::Impl {
 public:
  // The local map's cells are as large as the plane radius: a search visits at most
  // 3 x 3 x 3 of them.
  Impl(const LioOptions& o, const SE3& T_imu_lidar, const SE3& T_base_imu)
      : T_imu_lidar_(T_imu_lidar),
        T_base_imu_(T_base_imu),
        o_(o),
        local_(o.map_voxel_m, std::max(o.map_voxel_m, o.max_plane_distance_m)),
        global_(o.map_voxel_m, 8.0) {}

  void AddImu(const msg::Imu& m) {
    const double t = m.header.stamp_s;
    if (!std::isfinite(t) || !m.angular_velocity_radps.allFinite() ||
        !m.linear_acceleration_mps2.allFinite()) {
      throw std::invalid_argument("LioOdometry::AddImu: a non-finite sample at " +
                                  std::to_string(t) + " s");
    }
    if (!imu_.empty() && t < imu_.back().t_s) {
      throw std::invalid_argument("LioOdometry::AddImu: time goes backwards at " +
                                  std::to_string(t) + " s (the last sample at " +
                                  std::to_string(imu_.back().t_s) + " s)");
    }
    imu_.push_back({t, m.angular_velocity_radps, m.linear_acceleration_mps2});
  }

  void AddWheel(const msg::Odometry& m) {
    const double t = m.header.stamp_s, v = m.linear_velocity_mps.x();
    if (!std::isfinite(t) || !std::isfinite(v)) {
      throw std::invalid_argument("LioOdometry::AddWheel: a non-finite speed at " +
                                  std::to_string(t) + " s");
    }
    if (!wheel_.empty() && t < wheel_.back().t_s) {
      throw std::invalid_argument("LioOdometry::AddWheel: time goes backwards at " +
                                  std::to_string(t) + " s");
    }
    wheel_.push_back({t, v});
  }

  // The IMU covers the initialization window: a sample after it has come.
  bool ImuCoversInit() const {
    return !imu_.empty() && imu_.back().t_s > imu_.front().t_s + o_.init_static_s;
  }

  std::optional<LioEstimate> AddScan(const msg::PointCloud& cloud) {
    if (!o_.lidar_only && !initialized_) {
      if (!ImuCoversInit()) return std::nullopt;  // still standing for the initialization
      try {
        Initialize();
      } catch (const std::runtime_error&) {
        // Not standing still (or too few samples): the window slides on, and a later
        // sweep tries again from the last init_static_s of IMU.
        const double from = imu_.back().t_s - o_.init_static_s;
        while (imu_.size() > 1 && imu_.front().t_s < from) imu_.pop_front();
        return std::nullopt;
      }
    }
    const Sweep scan = ToSweep(cloud);
    if (scan.points.empty()) return std::nullopt;
    const double t_end = EndTime(scan);
    if (scans_ > 0 && !(t_end > t_)) return std::nullopt;  // out of order: skipped
    // The wheel factor needs the wheel's speed from the second sweep on.
    if (scans_ > 0 && UseWheel() && wheel_.empty()) return std::nullopt;
    LioEstimate e;
    e.first = scans_ == 0;
    if (e.first) {
      FirstScan(scan, t_end);
    } else {
      Step(scan, t_end, &e.correspondences, &e.iterations, &e.remapped_directions);
    }
    ++scans_;
    if (!o_.lidar_only && o_.marginal_prior) {
      e.state_sigma = information_.inverse().diagonal().cwiseSqrt();
    }
    const SE3 T_w_base = state_.pose * T_base_imu_.Inverse();
    e.pose.t_s = t_end;
    e.pose.position = T_w_base.translation();
    e.pose.orientation = T_w_base.rotation().quaternion();
    DropBefore(&imu_, t_);
    DropBefore(&wheel_, t_);
    return e;
  }

  bool initialized() const { return initialized_; }
  const NavState& state() const { return state_; }
  Eigen::Vector3d gravity_w() const { return o_.lidar_only ? Eigen::Vector3d::Zero() : g_; }
  std::vector<Eigen::Vector3d> Map() const { return global_.Points(); }

 private:
  bool UseWheel() const { return !o_.lidar_only && o_.wheel_speed_sigma_mps > 0.0; }

  // The wheel speed at t, linear between the samples (held beyond the ends).
  double WheelSpeedAt(double t) const {
    const auto [a, b, s] = Bracket(wheel_, t);
    return (1.0 - s) * a.speed_mps + s * b.speed_mps;
  }

  // The gyro rate of the sample in force at t.
  Eigen::Vector3d GyroAt(double t) const {
    auto it = std::upper_bound(imu_.begin(), imu_.end(), t,
                               [](double v, const ImuSample& s) { return v < s.t_s; });
    if (it != imu_.begin()) --it;
    return it->gyro_radps;
  }

 public:
  // Gravity, roll/pitch and the initial biases from the first static samples (lio.h).
  void Initialize() {
    if (initialized_) return;
    if (imu_.empty()) throw std::runtime_error("LioOdometry: no IMU sample (use lidar_only)");
    const double t0 = imu_.front().t_s;
    Eigen::Vector3d fa = Eigen::Vector3d::Zero(), wg = Eigen::Vector3d::Zero();
    std::vector<Eigen::Vector3d> acc;
    for (const ImuSample& s : imu_) {
      if (s.t_s > t0 + o_.init_static_s) break;
      fa += s.accel_mps2;
      wg += s.gyro_radps;
      acc.push_back(s.accel_mps2);
    }
    if (acc.size() < 10) {
      throw std::runtime_error(
          "LioOdometry: fewer than 10 IMU samples in the first init_static_s = " +
          std::to_string(o_.init_static_s) + " s");
    }
    fa /= static_cast<double>(acc.size());
    wg /= static_cast<double>(acc.size());
    double spread = 0.0;
    for (const Eigen::Vector3d& a : acc) spread = std::max(spread, (a - fa).norm());
    if (spread > 0.5 || wg.norm() > 0.05) {
      throw std::runtime_error(
          "LioOdometry: the first " + std::to_string(o_.init_static_s) +
          " s of IMU data are not static (specific force spread " + std::to_string(spread) +
          " m/s^2, mean rate " + std::to_string(wg.norm()) +
          " rad/s): the gravity initialisation needs the robot standing still");
    }
    // R_WB takes the measured up direction fa/|fa| onto +z (the smallest rotation: yaw 0).
    const Eigen::Quaterniond q =
        Eigen::Quaterniond::FromTwoVectors(fa.normalized(), Eigen::Vector3d::UnitZ());
    state_.pose = SE3(q, Eigen::Vector3d::Zero());
    g_ = Eigen::Vector3d(0, 0, -o_.gravity_mps2);
    state_.bias.gyro = wg;
    state_.bias.accel = fa - q.conjugate() * Eigen::Vector3d(0, 0, o_.gravity_mps2);
    // The first state's information (marginal_prior): the position and the yaw fix the
    // world frame (held as kHeldPositionSigmaM, in m and rad); roll and pitch, the
    // velocity (standing still) and the biases at the prior_* sigmas. The rotation's
    // tangent is the body frame's: the yaw axis is the world's z seen from the body.
    const Eigen::Vector3d z_b = q.conjugate() * Eigen::Vector3d::UnitZ();
    const double tilt = o_.prior_rotation_sigma_rad > 0.0 ? o_.prior_rotation_sigma_rad : 0.01;
    Matrix15 cov = Matrix15::Zero();
    cov.block<3, 3>(0, 0).setIdentity();
    cov.block<3, 3>(0, 0) *= kHeldPositionSigmaM * kHeldPositionSigmaM;
    cov.block<3, 3>(3, 3) = tilt * tilt * (Eigen::Matrix3d::Identity() - z_b * z_b.transpose()) +
                            kHeldPositionSigmaM * kHeldPositionSigmaM * z_b * z_b.transpose();
    const double sv = o_.prior_velocity_sigma_mps, sg = o_.prior_gyro_bias_sigma,
                 sa = o_.prior_accel_bias_sigma;
    cov.block<3, 3>(6, 6) = sv * sv * Eigen::Matrix3d::Identity();
    cov.block<3, 3>(9, 9) = sg * sg * Eigen::Matrix3d::Identity();
    cov.block<3, 3>(12, 12) = sa * sa * Eigen::Matrix3d::Identity();
    information_ = cov.inverse();
    initialized_ = true;
  }

 private:
  // Points of a scan in the body frame at t_end, deskewed with the body poses `poses`
  // (W frame) and T_end, the pose at t_end.
  std::vector<Eigen::Vector3d> Deskew(const Sweep& scan, const std::vector<TimedPose>& poses,
                                      const SE3& T_end) const {
    std::vector<Eigen::Vector3d> out;
    out.reserve(scan.points.size());
    const SE3 T_end_inv = T_end.Inverse();
    const double r0 = o_.min_range_m * o_.min_range_m, r1 = o_.max_range_m * o_.max_range_m;
    for (size_t i = 0; i < scan.points.size(); ++i) {
      const Eigen::Vector3d p = scan.points[i].cast<double>();
      const double n2 = p.squaredNorm();
      if (!(n2 >= r0 && n2 <= r1)) continue;
      const Eigen::Vector3d b = T_imu_lidar_ * p;
      if (poses.empty()) {
        out.push_back(b);
      } else {
        const double t = scan.t_s + (i < scan.time_s.size() ? scan.time_s[i] : 0.0f);
        out.push_back(T_end_inv * (PoseAt(poses, t) * b));
      }
    }
    return out;
  }

  void FirstScan(const Sweep& scan, double t_end) {
    t_ = t_end;
    prev_pose_ = state_.pose;
    prev_t_ = t_end;
    Insert(Deskew(scan, {}, state_.pose), true);
  }

  // The IMU between t_ and t_end, integrated from state_ at its bias; the poses at every
  // sample into *poses.
  ImuPreintegration Propagate(double t_end, std::vector<TimedPose>* poses) {
    ImuPreintegration pre(state_.bias, o_.imu_noise);
    const auto& imu = imu_;
    // The sample in force at t: the last one with t_s <= t (the first before it).
    auto it = std::upper_bound(imu.begin(), imu.end(), t_,
                               [](double v, const ImuSample& s) { return v < s.t_s; });
    if (it != imu.begin()) --it;
    double t = t_;
    poses->push_back({t, state_.pose});
    while (t < t_end - 1e-9) {
      const auto next = it + 1;
      const double t_next = next == imu.end() ? t_end : std::min(t_end, next->t_s);
      if (t_next > t + 1e-9) {
        pre.Integrate(it->gyro_radps, it->accel_mps2, t_next - t);
        poses->push_back({t_next, pre.Predict(state_, g_).pose});
      }
      t = std::max(t, t_next);
      if (next != imu.end() && next->t_s <= t + 1e-9) it = next;
    }
    return pre;
  }

  void Step(const Sweep& scan, double t_end, int* corr, int* iters, int* remapped) {
    *remapped = 0;
    std::vector<TimedPose> poses;
    NavState guess;
    std::unique_ptr<ImuPreintegration> pre;
    if (o_.lidar_only) {
      // Constant velocity: the twist of the last two poses (lio.h).
      const double dt_prev = std::max(t_ - prev_t_, 1e-6);
      const SE3::Tangent xi = (prev_pose_.Inverse() * state_.pose).Log() / dt_prev;
      const double span = t_end - t_;
      const int n = 10;
      for (int k = 0; k <= n; ++k) {
        const double s = span * k / n;
        poses.push_back({t_ + s, state_.pose * SE3::Exp(xi * s)});
      }
      guess = state_;
      guess.pose = poses.back().pose;
    } else {
      pre = std::make_unique<ImuPreintegration>(Propagate(t_end, &poses));
      guess = pre->Predict(state_, g_);
    }
    const std::vector<Eigen::Vector3d> deskewed = Deskew(scan, poses, guess.pose);
    const std::vector<Eigen::Vector3d> source = VoxelDownsample(deskewed, o_.scan_voxel_m);

    // Parameter blocks.
    WindowBlocks w;
    w.Set(state_, guess);  // guess carries state_'s bias
    double *pose_i = w.pose_i, *pose_j = w.pose_j, *v_i = w.v_i, *v_j = w.v_j, *b_i = w.b_i,
           *b_j = w.b_j;
    // The robust loss acts on the whitened residual, so its scale is whitened too.
    const std::unique_ptr<ceres::LossFunction> loss =
        detail::MakeRobustLoss(o_.loss, o_.loss_scale_m / o_.point_sigma_m);
    // The manifolds are the runner's (pose_j's is swapped for the degeneracy-aware one).
    ceres::Problem::Options po;
    po.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
    ceres::Problem problem(po);
    const opt::SE3Manifold se3;
    std::unique_ptr<ceres::Manifold> subspace;
    std::vector<WindowTerm> terms;
    problem.AddParameterBlock(pose_j, kPose, const_cast<opt::SE3Manifold*>(&se3));
    std::vector<detail::PointMatch> matches(source.size());
    // The LiDAR residuals act on pose_l, a copy of pose_j restricted to the directions the
    // scan observes and tied to pose_j in them (lio.h); with the degeneracy-aware update
    // off, on pose_j.
    const bool split = o_.degeneracy_threshold > 0.0;
    double pose_l[kPose];
    std::copy(pose_j, pose_j + kPose, pose_l);
    double* lidar_pose = split ? pose_l : pose_j;
    Eigen::Matrix<double, 6, 6> tie_w = Eigen::Matrix<double, 6, 6>::Identity() / kTieSigma;
    if (split) {
      problem.AddParameterBlock(pose_l, kPose, const_cast<opt::SE3Manifold*>(&se3));
      problem.AddResidualBlock(
          new ceres::AutoDiffCostFunction<PoseTie, 6, kPose, kPose>(new PoseTie(&tie_w)), nullptr,
          pose_l, pose_j);
    }
    detail::AddChunkedResiduals<1>(source, matches, loss.get(), lidar_pose, &problem);
    if (o_.lidar_only) {
      problem.AddResidualBlock(
          new ceres::AutoDiffCostFunction<PosePrior, 6, kPose>(new PosePrior(
              guess.pose, o_.cv_prior_translation_sigma_m, o_.cv_prior_rotation_sigma_rad)),
          nullptr, pose_j);
    } else {
      problem.AddParameterBlock(pose_i, kPose, const_cast<opt::SE3Manifold*>(&se3));
      if (o_.marginal_prior) {
        // The last solve's marginal on state i (lio.h).
        problem.AddResidualBlock(new ceres::AutoDiffCostFunction<MarginalPrior, 15, kPose, 3, 6>(
                                     new MarginalPrior(state_, SqrtInformation(information_))),
                                 nullptr, pose_i, v_i, b_i);
      } else if (o_.prior_rotation_sigma_rad > 0.0) {
        // The attitude of state i free about its estimate, its position held (lio.h: what
        // lets the accelerometer's gravity correct roll and pitch).
        problem.AddResidualBlock(
            new ceres::AutoDiffCostFunction<PosePrior, 6, kPose>(
                new PosePrior(state_.pose, kHeldPositionSigmaM, o_.prior_rotation_sigma_rad)),
            nullptr, pose_i);
      } else {
        problem.SetParameterBlockConstant(pose_i);
      }
      // The factors the carried information is made of (their blocks' window offsets).
      const auto add = [&](ceres::CostFunction* cost, std::vector<double*> blocks,
                           std::vector<int> offsets) {
        problem.AddResidualBlock(cost, nullptr, blocks);
        terms.push_back({cost, {blocks.begin(), blocks.end()}, std::move(offsets)});
      };
      add(MakeImuFactor(*pre, g_), {pose_i, v_i, b_i, pose_j, v_j, b_j}, kImuTermOffsets);
      add(MakeBiasRandomWalkFactor(o_.imu_noise, pre->dt()), {b_i, b_j}, kBiasWalkOffsets);
      if (!o_.marginal_prior) {
        problem.AddResidualBlock(
            new ceres::AutoDiffCostFunction<VectorPrior<3>, 3, 3>(new VectorPrior<3>(
                state_.velocity,
                Eigen::Vector3d::Constant(UseWheel() ? o_.wheel_prior_velocity_sigma_mps
                                                     : o_.prior_velocity_sigma_mps))),
            nullptr, v_i);
        Eigen::Matrix<double, 6, 1> b0, bs;
        b0 << state_.bias.gyro, state_.bias.accel;
        bs << Eigen::Vector3d::Constant(o_.prior_gyro_bias_sigma),
            Eigen::Vector3d::Constant(o_.prior_accel_bias_sigma);
        problem.AddResidualBlock(
            new ceres::AutoDiffCostFunction<VectorPrior<6>, 6, 6>(new VectorPrior<6>(b0, bs)),
            nullptr, b_i);
      }
      if (UseWheel()) {
        add(new ceres::AutoDiffCostFunction<WheelSpeedFactor, 3, kPose, 3>(new WheelSpeedFactor(
                WheelSpeedAt(t_end), GyroAt(t_end) - state_.bias.gyro, T_base_imu_.Inverse(),
                o_.wheel_speed_sigma_mps, o_.wheel_lateral_sigma_mps)),
            {pose_j, v_j}, kVelocityJOffsets);
      }
      if (o_.nhc_vertical_sigma_mps > 0.0) {
        add(MakeVerticalVelocityFactor(GyroAt(t_end) - state_.bias.gyro, T_base_imu_.Inverse(),
                                       o_.nhc_vertical_sigma_mps),
            {pose_j, v_j}, kVelocityJOffsets);
      }
    }
    ceres::Solver::Options so;
    so.linear_solver_type = ceres::DENSE_NORMAL_CHOLESKY;
    so.max_num_iterations = o_.ceres_iterations;
    so.num_threads = 1;
    so.logging_type = ceres::SILENT;
    so.minimizer_progress_to_stdout = false;

    std::vector<std::vector<Eigen::Vector3d>> nbrs(static_cast<size_t>(o_.num_threads));
    std::vector<std::vector<double>> d2(nbrs.size());
    int active = 0;
    // The observed pose directions of the last degeneracy analysis (all when it is off).
    Eigen::Matrix<double, 6, Eigen::Dynamic> observed = Eigen::Matrix<double, 6, 6>::Identity();
    for (int it = 0; it < o_.max_iterations; ++it) {
      const SE3 T = opt::SE3ParametersToPose(lidar_pose);
      const SE3 T_j = opt::SE3ParametersToPose(pose_j);
      const Eigen::Vector3d sensor = T * T_imu_lidar_.translation();
      ParallelFor(
          source.size(), o_.num_threads,
          [&](size_t k, int th) {
            const auto t = static_cast<size_t>(th);
            matches[k].active =
                FitPlane(local_, T * source[k], sensor, o_, &nbrs[t], &d2[t], &matches[k]);
          },
          detail::kPointGrain);
      active = 0;
      for (const detail::PointMatch& m : matches) active += m.active;
      *iters = it + 1;
      if (active < o_.min_correspondences) break;
      if (o_.degeneracy_threshold > 0.0) {
        // Zhang, Kaess & Singh (ICRA 2016): the directions the scan does not observe keep
        // the prediction (lio.h). Re-analysed at every re-association.
        Eigen::Matrix<double, 6, 6> info = ScanInformation(source, matches, T, loss.get());
        PoseDegeneracy dg = AnalyzePoseDegeneracy(info, o_.degeneracy_threshold);
        *remapped = dg.degenerate;  // what the scan does not observe
        if (o_.imu_tilt) {
          // Roll and pitch (the body tangent's phi_x, phi_y: the tilt, near level) left to
          // the IMU (lio.h): the LiDAR's information without them, i.e. given them.
          info.block<2, 6>(3, 0).setZero();
          info.block<6, 2>(0, 3).setZero();
          dg = AnalyzePoseDegeneracy(info, o_.degeneracy_threshold);
        }
        observed = dg.Observed();
        tie_w = observed * observed.transpose() / kTieSigma;
        if (dg.degenerate == 6) {
          problem.SetParameterBlockConstant(lidar_pose);
        } else {
          problem.SetParameterBlockVariable(lidar_pose);
          std::unique_ptr<ceres::Manifold> next;
          if (dg.degenerate > 0) next.reset(NewSubspaceSE3Manifold(dg.Observed()));
          problem.SetManifold(lidar_pose, next ? next.get() : const_cast<opt::SE3Manifold*>(&se3));
          subspace = std::move(next);
        }
      }
      ceres::Solver::Summary summary;
      ceres::Solve(so, &problem, &summary);
      const SE3 d = T_j.Inverse() * opt::SE3ParametersToPose(pose_j);
      if (d.translation().norm() < o_.convergence_m && d.rotation().angle() < o_.convergence_rad) {
        break;
      }
    }
    *corr = active;

    NavState next = guess;
    const bool registered = active >= o_.min_correspondences;
    if (registered) {
      next.pose = opt::SE3ParametersToPose(pose_j);
      if (!o_.lidar_only) {
        next.velocity = Eigen::Vector3d(v_j[0], v_j[1], v_j[2]);
        next.bias.gyro = Eigen::Vector3d(b_j[0], b_j[1], b_j[2]);
        next.bias.accel = Eigen::Vector3d(b_j[3], b_j[4], b_j[5]);
      }
    }
    if (!o_.lidar_only && o_.marginal_prior) {
      // The information carried into the next window (lio.h): the LiDAR's only in the
      // directions the update used (none when the scan kept its prediction), so the
      // covariance grows in the degenerate ones. Taken at the solution, or at the
      // prediction when the scan was not registered (the window's blocks hold the
      // solve's values then: they are reset to the prediction).
      Eigen::Matrix<double, 6, 6> lidar = Eigen::Matrix<double, 6, 6>::Zero();
      if (registered) {
        const Eigen::Matrix<double, 6, 6> full =
            ScanInformation(source, matches, next.pose, loss.get());
        const Eigen::Matrix<double, 6, 6> P = observed * observed.transpose();
        lidar = P * full * P;
      } else {
        w.Set(state_, guess);
      }
      information_ = CarriedInformation(information_, terms, 0.5 * (lidar + lidar.transpose()));
      if (o_.map_drift_rotation_sigma > 0.0) {
        // The map's attitude drift (lio.h): a random walk on the carried attitude.
        Matrix15 cov = information_.inverse();
        cov.block<3, 3>(3, 3).diagonal().array() +=
            o_.map_drift_rotation_sigma * o_.map_drift_rotation_sigma * pre->dt();
        information_ = cov.inverse();
        information_ = 0.5 * (information_ + information_.transpose()).eval();
      }
    }
    prev_pose_ = state_.pose;
    prev_t_ = t_;
    state_ = next;
    t_ = t_end;
    // The deskewed points moved from the guess to the solution keep their relative motion.
    Insert(deskewed, false);
  }

  // The registered points go into the output map at once and into the searched local
  // map every map_update_every scans (lio.h step 5: why the lag).
  void Insert(const std::vector<Eigen::Vector3d>& deskewed, bool first) {
    // Downsampled first (the body frame's voxels are not the map's, so this only thins
    // the points that would fall into one map voxel anyway, at half the cost).
    for (const Eigen::Vector3d& p : VoxelDownsample(deskewed, 0.5 * o_.map_voxel_m)) {
      const Eigen::Vector3d w = state_.pose * p;
      pending_.push_back(w);
      global_.Insert(w);
    }
    if (first || ++since_update_ >= o_.map_update_every) {
      for (const Eigen::Vector3d& w : pending_) local_.Insert(w);
      pending_.clear();
      local_.Crop(state_.pose.translation(), o_.map_radius_m);
      since_update_ = 0;
    }
  }

  const SE3 T_imu_lidar_, T_base_imu_;
  const LioOptions o_;
  std::deque<ImuSample> imu_;
  std::deque<WheelSample> wheel_;
  bool initialized_ = false;
  long scans_ = 0;  // registered
  NavState state_;
  double t_ = 0.0;
  SE3 prev_pose_;
  double prev_t_ = 0.0;
  Eigen::Vector3d g_ = Eigen::Vector3d::Zero();
  Matrix15 information_ = Matrix15::Identity();  ///< of state_ (marginal_prior)
  VoxelHashMap3 local_;                          ///< cropped, searched
  VoxelHashMap3 global_;  ///< never cropped: the output map (its cells only group it)
  std::vector<Eigen::Vector3d> pending_;  ///< registered, not yet in local_
  int since_update_ = 0;
};

double SweepEndTime(const msg::PointCloud& sweep) { return EndTime(ToSweep(sweep)); }

LioOdometry::LioOdometry(const LioOptions& options, const opt::SE3& T_imu_lidar,
                         const opt::SE3& T_base_imu) {
  ValidateLioOptions(options);
  impl_ = std::make_unique<Impl>(options, T_imu_lidar, T_base_imu);
}
LioOdometry::~LioOdometry() = default;
void LioOdometry::AddImu(const msg::Imu& imu) { impl_->AddImu(imu); }
void LioOdometry::AddWheel(const msg::Odometry& odometry) { impl_->AddWheel(odometry); }
std::optional<LioEstimate> LioOdometry::AddScan(const msg::PointCloud& sweep) {
  return impl_->AddScan(sweep);
}
void LioOdometry::Initialize() { impl_->Initialize(); }
bool LioOdometry::initialized() const { return impl_->initialized(); }
const NavState& LioOdometry::state() const { return impl_->state(); }
Eigen::Vector3d LioOdometry::gravity_w() const { return impl_->gravity_w(); }
std::vector<Eigen::Vector3d> LioOdometry::Map() const { return impl_->Map(); }

Eigen::Matrix<double, 15, 15> MarginalizeImuWindow(const Eigen::Matrix<double, 15, 15>& prior_i,
                                                   const NavState& i, const NavState& j,
                                                   const ImuPreintegration& pre,
                                                   const Eigen::Vector3d& gravity_w,
                                                   const Eigen::Matrix<double, 6, 6>& lidar_j) {
  if (!prior_i.allFinite() || !lidar_j.allFinite()) {
    throw std::runtime_error(
        "MarginalizeImuWindow: the prior or the LiDAR information is not finite");
  }
  WindowBlocks w;
  w.Set(i, j);
  const std::unique_ptr<ceres::CostFunction> imu(MakeImuFactor(pre, gravity_w));
  const std::unique_ptr<ceres::CostFunction> walk(MakeBiasRandomWalkFactor(pre.noise(), pre.dt()));
  const std::vector<WindowTerm> terms = {
      {imu.get(), {w.pose_i, w.v_i, w.b_i, w.pose_j, w.v_j, w.b_j}, kImuTermOffsets},
      {walk.get(), {w.b_i, w.b_j}, kBiasWalkOffsets}};
  return CarriedInformation(prior_i, terms, lidar_j);
}

LioResult RunLio(const LioSequence& seq, const LioOptions& options,
                 const std::function<void(size_t, size_t)>& progress) {
  LioOdometry lio(options, seq.T_imu_lidar, seq.T_base_imu);
  if (seq.scans.empty()) throw std::runtime_error("RunLio: the sequence has no scan");
  const bool imu_mode = !options.lidar_only;
  if (imu_mode && seq.imu.empty())
    throw std::runtime_error("RunLio: no IMU sample (use lidar_only)");
  if (imu_mode && options.wheel_speed_sigma_mps > 0.0 && seq.wheel.empty()) {
    throw std::runtime_error(
        "RunLio: wheel_speed_sigma_mps > 0 but the sequence has no wheel odometry (/odom)");
  }
  // Each series up to its first sample after `t` (the sweeps use the samples up to
  // their last point; interpolation also the next).
  size_t i = 0, w = 0;
  const auto feed = [&](double t) {
    for (; imu_mode && i < seq.imu.size() && (i == 0 || seq.imu[i - 1].header.stamp_s <= t); ++i)
      lio.AddImu(seq.imu[i]);
    for (; imu_mode && w < seq.wheel.size() && (w == 0 || seq.wheel[w - 1].header.stamp_s <= t);
         ++w)
      lio.AddWheel(seq.wheel[w]);
  };
  if (imu_mode) {  // the initialization window first
    feed(seq.imu.front().header.stamp_s + options.init_static_s);
    lio.Initialize();
  }
  LioResult result;
  double corr_sum = 0.0, iter_sum = 0.0;
  for (size_t k = 0; k < seq.scans.size(); ++k) {
    const msg::PointCloud& scan = seq.scans[k];
    feed(SweepEndTime(scan));
    const std::optional<LioEstimate> e = lio.AddScan(scan);
    if (e) {
      if (!e->first) {
        result.remapped_scans += e->remapped_directions > 0;
        result.remapped_directions += e->remapped_directions;
        corr_sum += e->correspondences;
        iter_sum += e->iterations;
        result.degenerate_scans += e->correspondences < options.min_correspondences;
      }
      ++result.scans;
      if (imu_mode && options.marginal_prior) result.state_sigma.push_back(e->state_sigma);
      result.trajectory.push_back(e->pose);
    }
    if (progress) progress(k + 1, seq.scans.size());
  }
  if (result.trajectory.empty()) throw std::runtime_error("RunLio: no scan could be registered");
  const int solved = std::max(1, result.scans - 1);
  result.mean_correspondences = corr_sum / solved;
  result.mean_iterations = iter_sum / solved;
  result.duration_s = result.trajectory.back().t_s - seq.scans.front().header.stamp_s;
  result.map = lio.Map();
  result.final_bias = lio.state().bias;
  result.gravity_w = lio.gravity_w();
  return result;
}

LioMetrics EvaluateLio(const std::vector<StampedPose>& estimate,
                       const std::vector<StampedPose>& reference) {
  const auto pairs = AssociateByTime(reference, estimate, 0.02);
  if (pairs.size() < 3) {
    throw std::invalid_argument("EvaluateLio: only " + std::to_string(pairs.size()) +
                                " estimated poses associate with the reference (need 3)");
  }
  std::vector<Eigen::Isometry3d> ref, est;
  for (const auto& [i, j] : pairs) {
    ref.push_back(ToIsometry(reference[static_cast<size_t>(i)]));
    est.push_back(ToIsometry(estimate[static_cast<size_t>(j)]));
  }
  LioMetrics m;
  m.associated = static_cast<int>(pairs.size());
  for (size_t k = 1; k < ref.size(); ++k) {
    m.distance_m += (ref[k].translation() - ref[k - 1].translation()).norm();
  }
  if (m.distance_m < 1.0) {
    throw std::invalid_argument("EvaluateLio: the reference path is " +
                                std::to_string(m.distance_m) + " m long (need >= 1 m)");
  }
  m.ate_rmse_m = ComputeAte(ref, est, Alignment::kSE3).translation_m.rmse;
  const Eigen::Isometry3d anchor = ref.front() * est.front().inverse();
  m.drift_percent = 100.0 *
                    ((anchor * est.back()).translation() - ref.back().translation()).norm() /
                    m.distance_m;
  return m;
}

}  // namespace strnav::estimation
