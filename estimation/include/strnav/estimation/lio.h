// LiDAR-inertial odometry (LIO): per-scan registration of a deskewed 3D LiDAR sweep to a
// local voxel map, jointly with a preintegrated IMU factor (imu_preintegration.h), as one
// Ceres problem per scan. A `lidar_only` mode runs the same code without the IMU.
// LioOdometry is the streaming interface (AddImu, AddWheel, AddScan -> a pose per sweep);
// RunLio runs it over a recorded sequence.
//
// The window. Each scan j is solved in a two-state window (i = the previous scan, j = this
// one) over pose_i, v_i, b_i, pose_j, v_j, b_j with Forster's IMU factor (i -> j), the bias
// random walk (b_i -> b_j), the point-to-plane residuals of scan j and a prior on state i,
// one of two (marginal_prior):
//  - the marginal (marginal_prior: true, the default): the information of the last solve's
//    state j, carried as the prior on the next window's state i, i.e. an iterated EKF, or a
//    fixed-lag smoother of length 1 (Xu et al., "FAST-LIO2", T-RO 2022, for the iterated EKF
//    view; the marginalization as in sliding-window VIO, Leutenegger et al. 2015): the
//    window's Gauss-Newton Hessian H over the 30 tangent parameters (pose_i, v_i, b_i,
//    pose_j, v_j, b_j; poses in SE3Manifold's body tangent) from the prior's information,
//    the Jacobians of the IMU, bias-walk and wheel factors at the solution, and the
//    LiDAR's information on pose_j (J^T J with the robust loss's weights, only in the
//    directions the degeneracy-aware update used, so that the covariance grows in the
//    others), then state i marginalized out: Lambda_j = H_jj - H_ji H_ii^-1 H_ij (Schur
//    complement). The carried attitude gets a random walk, map_drift_rotation_sigma: the
//    LiDAR's information is relative to a map built from the estimates themselves, which
//    drifts. MarginalizeImuWindow is this on the IMU alone (tested against the EKF's
//    propagation in closed form);
//  - fixed sigmas (marginal_prior: false): pose_i's position held (to kHeldPositionSigmaM),
//    its attitude at prior_rotation_sigma_rad, v_i and b_i at prior_velocity_sigma_mps and
//    prior_*_bias_sigma, all about the previous estimates and re-anchored at every scan.
//
// What a straight featureless stretch leaves unobserved. Once the motion along a corridor
// is not observed, the pitch error against gravity and the accelerometer's x bias form one
// combination (g theta + b_ax) that nothing separates; the LiDAR holds the attitude to a
// map built from the estimates, whose tilt random-walks, and g times each change of that
// tilt goes into the velocity. The wheel factor (which observes the motion along the
// corridor) and imu_tilt (roll and pitch from the IMU) address it; both are below.
//
// The degeneracy-aware update (Zhang, Kaess & Singh, "On degeneracy of optimization-based
// state estimation problems", ICRA 2016). At every re-association the LiDAR's Gauss-Newton
// information on the pose (PointToPlaneInformation: each residual whitened by its sigma,
// PointPlaneSigma, weighted by the robust loss, in the body-frame tangent) is eigen-decomposed; the
// directions whose eigenvalue is below degeneracy_threshold are degenerate. The point-to-plane
// residuals act on pose_l, the LiDAR's copy of pose_j, whose update is restricted to the span of
// the observed directions (NewSubspaceSE3Manifold: Zhang et al.'s solution remapping done inside
// the solve) and which is tied to pose_j in those directions only (a 6-residual tie U U^T dx /
// kTieSigma, dx = the tangent of pose_l^-1 pose_j): the scan acts on pose_j where it observes it,
// and in the degenerate directions pose_j is the other factors' (the IMU's propagation of state i,
// the wheel speed). With degeneracy_threshold 0 (off) the residuals act on pose_j directly.
// 1/sqrt(eigenvalue) is the scan's standard deviation along the (unit) direction: the default
// 1500 keeps what one scan pins down worse than 2.6 cm (or 26 mrad) out of the LiDAR's update.
//
// Per scan (times: a sweep's state is at its last point, t_j = stamp + max point time):
//  1. IMU propagation from state i over [t_i, t_j] (samples held piecewise constant),
//     recording the pose at every IMU sample; it gives the initial guess of state j.
//  2. Deskew: each point, measured at t = stamp + time, is moved into the body frame at
//     t_j with the propagated poses (interpolated): p_j = T_j^-1 T(t) T_imu_lidar p.
//  3. Voxel downsampling (scan_voxel_m, icp3d.h's VoxelDownsample).
//  4. Re-associations (max_iterations): for each point, its plane_neighbors nearest map
//     points within max_plane_distance_m (the local map's voxel-hash search,
//     voxel_map.h); the plane through them (centroid, eigenvector of the smallest
//     eigenvalue of their covariance) is used when plane_neighbors are found, every
//     neighbour is within max_plane_thickness_m of the plane and they spread at least
//     min_plane_width_m (RMS) along its second axis (not one line: a ring's arc on the
//     ground fixes no plane); residual r = n^T (T_j p - c) / sigma through a robust loss
//     (Cauchy or Huber on r, its scale loss_scale_m / point_sigma_m: the knee is at
//     loss_scale_m for a residual at point_sigma_m and farther for one with a larger
//     sigma; 64 points' residuals per Ceres block with the loss applied inside, icp3d's
//     exact reformulation), with
//       sigma^2 = point_sigma_m^2 + (point_angular_sigma_rad |ray x n|)^2
//     (PointPlaneSigma; ray = the point less the LiDAR's origin). The second term is the
//     part along the normal of an angular error a at range |ray| (the scan's attitude
//     error, the map's, which the estimates built, and the beam's width): a plane seen at
//     grazing incidence far away (the ground ahead, 45 m away for the lowest ring but one)
//     weighs less, a plane facing the sensor does not, so the far ground cannot hold the
//     scan's tilt to the map's own. The neighbourhood (16 points within 2 m by default)
//     spans two rings of a surface first seen far away (one scan's rings, 2 deg apart,
//     are 1.6 m apart at 45 m). Then ceres_iterations Levenberg-Marquardt iterations of
//     the whole window. Stop when pose_j moved less than convergence_m and
//     convergence_rad.
//  5. Map maintenance: the deskewed points (voxel-downsampled at map_voxel_m / 2),
//     registered with T_j, go into the local map (a VoxelHashMap3, voxel_map.h:
//     incremental, nothing to rebuild) every map_update_every scans, unless their voxel
//     (map_voxel_m) already holds a point (the first insertion wins); then the points
//     farther than map_radius_m from the robot are dropped. A scan is thus registered to
//     the map of the scans at least map_update_every back. A second voxel map (same voxel,
//     never cropped, updated at once) collects the whole registered map for output
//     (map.pcd).
//
// Wheel odometry (optional, IMU mode only; off by default, wheel_speed_sigma_mps = 0: the
// LIO proper uses the LiDAR and the IMU alone): with wheel_speed_sigma_mps > 0 the window
// also holds a velocity factor at t_j (and the velocity prior is
// wheel_prior_velocity_sigma_mps: the wheel observes the velocity at every scan, and a
// tight prior would outweigh it). The base's velocity in its own frame from the IMU state,
//   v_B = R_IB^T (R_WI^T v_W + w_I x p_IB)
// (p_IB the base origin in the IMU frame, w_I the gyro rate at t_j less the bias), against
// the wheel speed s at t_j (interpolated) and the non-holonomic constraint of a wheeled
// base (no lateral and no vertical speed):
//   r = [(v_B.x - s) / wheel_speed_sigma_mps, v_B.y / wheel_lateral_sigma_mps,
//        v_B.z / wheel_lateral_sigma_mps].
// It observes the motion along a featureless corridor, which neither the LiDAR nor (for
// long) the IMU does; what it does not observe is the map's tilt (a straight drive does
// not, wheel or not).
//
// Roll and pitch from the IMU (imu_tilt, with marginal_prior; off by default, on in the
// shipped wheel configuration data/configs/lio_wheel.yaml). The LiDAR's roll and pitch are
// relative to the local map, which the estimates themselves built, and whose ground bends
// where a patch of it went in with the pitch error of the pose that first saw it. With
// imu_tilt the LiDAR's information leaves out the two tilt directions of the pose tangent
// (phi_x, phi_y in the body frame, the tilt while near level: their rows and columns
// zeroed), so pose_l's tilt stays at the prediction and the tie and the carried information
// hold none: roll and pitch are the iterated EKF's, from the gyro and the accelerometer's
// gravity. That needs the marginal prior (the fixed sigmas carry no attitude from scan to
// scan), checked. The accelerometer sees g theta + b_a; with the wheel's speed the
// acceleration along the corridor is known, and the bias random walk is slower than the
// map's bends, so the filter tells the tilt from the bias. Without the wheel the motion
// along a corridor is unobserved and g theta and the acceleration cannot be told apart,
// so it is not the default. remapped_scans counts what the scan does not observe, not the
// two tilt directions.
//
// The vertical non-holonomic constraint alone (nhc_vertical_sigma_mps, IMU mode; off by
// default): a wheeled ground vehicle does not move along its own vertical axis
// (Dissanayake, Sukkarieh, Nebot & Durrant-Whyte, IEEE T-RA 17(5), 2001), so the window
// holds r = v_B.z / nhc_vertical_sigma_mps at t_j (v_B as above, no wheel speed needed;
// MakeVerticalVelocityFactor). A pitch error theta with the velocity level gives v_B.z =
// v sin(theta), so the constraint sees the attitude against the velocity's direction, not
// against gravity: tilting the velocity with the attitude satisfies it, and in a straight
// drive g theta + b_ax stays the one combination the IMU sees. It is therefore no cure for
// the corridor's tilt.
//
// lidar_only: no IMU factor, no bias, no IMU in the deskew. The motion over the sweep and
// the initial guess come from a constant-velocity model (the twist of the last two
// poses), and a weak constant-velocity prior on pose_j (cv_prior_*_sigma) keeps
// degenerate directions (a featureless corridor) at the prediction; the degeneracy-aware
// update applies as in IMU mode (the prediction kept is then the constant-velocity one).
//
// Gravity and the world frame: the first init_static_s seconds of IMU samples must be
// static (the robot standing still; checked: the spread of the specific force and the
// mean rate). Their mean specific force gives the direction of gravity, hence roll and
// pitch of the IMU (yaw 0); the world frame W is the IMU frame at the start rotated so
// that z is up, origin at the IMU; g_W = (0, 0, -gravity_mps2); the mean rate is the
// initial gyro bias and the accelerometer bias starts at mean - R^T (0, 0, g). Without
// IMU (lidar_only) the world frame is the first body frame.
//
// Metrics (EvaluateLio):
//  - ate_rmse_m: ATE (metrics.h, SE(3) Umeyama alignment) of the base_link poses at the
//    scan times against the ground truth (associated by time within 0.02 s);
//  - drift_percent: end-point drift: the estimate anchored at its first pose onto the
//    reference's first pose, 100 * |p_est(end) - p_ref(end)| / (the reference's path
//    length);
//  - distance_m: that path length.
#pragma once

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "strnav/common/messages.h"
#include "strnav/common/params.h"
#include "strnav/estimation/icp3d.h"
#include "strnav/estimation/imu_preintegration.h"
#include "strnav/estimation/tum_io.h"
#include "strnav/optimization/se3.h"

namespace ceres {
class CostFunction;
class Manifold;
}  // namespace ceres

namespace strnav::estimation {

struct LioOptions {
  bool lidar_only = false;
  // Scan preprocessing.
  double min_range_m = 1.0;    ///< closer returns are dropped
  double max_range_m = 100.0;  ///< farther returns are dropped
  double scan_voxel_m = 0.6;   ///< downsampling of the points registered
  // Map.
  double map_voxel_m = 0.3;    ///< one point per voxel
  double map_radius_m = 60.0;  ///< crop radius around the robot
  int map_update_every = 4;    ///< scans between local map updates (insert, crop)
  // Registration.
  /// Neighbours of a plane (with max_plane_distance_m): a plane from one scan's rings on a
  /// surface first seen far away (2 deg apart: 1.6 m at 45 m) needs neighbours from two
  /// of them.
  int plane_neighbors = 16;
  double max_plane_distance_m = 2.0;   ///< farthest neighbour
  double max_plane_thickness_m = 0.1;  ///< every neighbour this close to the plane
  double min_plane_width_m = 0.05;     ///< RMS spread along the plane's second axis
  int max_iterations = 4;              ///< re-associations per scan
  int ceres_iterations = 3;            ///< LM iterations per re-association
  RobustLoss loss = RobustLoss::kCauchy;
  double loss_scale_m = 0.1;    ///< of the robust loss, in metres at point_sigma_m (step 4)
  double point_sigma_m = 0.05;  ///< r is whitened by it (weighs the LiDAR against the IMU)
  /// The angular error of a point (rad; see the header, step 4: the scan's and the map's
  /// attitude errors, the beam): r's sigma is sqrt(point_sigma_m^2 + (a |ray x n|)^2),
  /// so a far plane seen at grazing incidence (the ground ahead) weighs less and one
  /// facing the sensor does not. 0: off (every residual at point_sigma_m).
  double point_angular_sigma_rad = 0.003;
  double convergence_m = 1e-3;
  double convergence_rad = 1e-4;
  int min_correspondences = 30;  ///< fewer: the scan keeps its prediction
  /// Degeneracy-aware update (see the header): the pose directions whose eigenvalue of
  /// the LiDAR information (each residual whitened by its sigma, PointPlaneSigma;
  /// body-frame tangent, m and rad) is
  /// below this keep the prediction. 0: off.
  double degeneracy_threshold = 1500.0;
  /// Threads of the plane fits (step 4) on fixed index ranges: the result does not depend
  /// on it.
  int num_threads = 1;
  // IMU.
  ImuNoise imu_noise;
  double gravity_mps2 = 9.80665;
  double init_static_s = 0.5;
  /// The window's prior on the previous state (see the header): true (the default), the
  /// marginal information of the last solve (15 x 15, the Schur
  /// complement of its Hessian; the prior_* sigmas below then only give the first
  /// state's); false, the fixed sigmas below re-anchored at every scan.
  bool marginal_prior = true;
  /// Roll and pitch from the IMU alone (see the header): the LiDAR's update leaves them out
  /// (as if degenerate). Needs marginal_prior (the fixed sigmas carry no attitude between
  /// scans) and degeneracy_threshold > 0 (the tied copy). false (the default) for the
  /// LiDAR + IMU odometry; true is the wheel-aided configuration
  /// (data/configs/lio_wheel.yaml).
  bool imu_tilt = false;
  /// marginal_prior only: a random walk added to the carried attitude (rad/sqrt(s)), the
  /// drift of the map the LiDAR registers to (its information is relative to that map).
  double map_drift_rotation_sigma = 1e-3;
  double prior_velocity_sigma_mps = 0.01;
  /// The previous pose's attitude free with this prior (rad; its position held); 0: the
  /// whole previous pose held constant.
  double prior_rotation_sigma_rad = 0.01;
  double prior_gyro_bias_sigma = 1e-3;   ///< rad/s
  double prior_accel_bias_sigma = 1e-2;  ///< m/s^2
  // Wheel odometry (see the header; IMU mode only).
  double wheel_speed_sigma_mps = 0.0;     ///< 0: no wheel factor (the default)
  double wheel_lateral_sigma_mps = 0.05;  ///< of the non-holonomic constraint
  /// prior_velocity_sigma_mps when the wheel factor is on (the wheel observes the
  /// velocity at every scan, which a prior as tight as prior_velocity_sigma_mps would
  /// outweigh).
  double wheel_prior_velocity_sigma_mps = 0.05;
  /// The vertical non-holonomic constraint without the wheels (IMU mode): a factor
  /// v_B.z / nhc_vertical_sigma_mps on the current velocity (see the header); 0: off.
  double nhc_vertical_sigma_mps = 0.0;
  // lidar_only.
  double cv_prior_translation_sigma_m = 0.1;
  double cv_prior_rotation_sigma_rad = 0.02;
};

/// The keys of a LIO YAML, their units, ranges and meaning (`strnav config describe lio`).
const params::Schema<LioOptions>& LioOptionsSchema();
/// The rules of LioOptionsSchema; throws std::invalid_argument "lio: key: what".
void ValidateLioOptions(const LioOptions& options);
/// Reads a LIO YAML (LioOptionsSchema), every key optional. Throws std::runtime_error
/// "path:line: key: what" (missing file, bad YAML, unknown key, wrong type, value out of
/// range).
LioOptions LoadLioOptions(const std::string& path);

/// One scan's estimate (LioOdometry::AddScan).
struct LioEstimate {
  StampedPose pose;  ///< the base frame in W at the scan's last point (t_j)
  /// Active point-to-plane correspondences and re-associations (0 for the first scan).
  int correspondences = 0;
  int iterations = 0;
  /// The pose directions the scan did not observe (kept at the prediction).
  int remapped_directions = 0;
  bool first = false;  ///< the first scan: it only starts the map
  /// IMU mode with marginal_prior (else zero): the marginal standard deviations of the
  /// state carried into the next window, (rho, phi, v, b_g, b_a) in the tangent of the
  /// window (rho, phi in the body frame at t_j; v, b as their vectors).
  Eigen::Matrix<double, 15, 1> state_sigma = Eigen::Matrix<double, 15, 1>::Zero();
};

/// The odometry online: IMU samples, wheel odometry and LiDAR sweeps as they arrive
/// (the messages of strnav/common/messages.h), a pose per registered sweep.
///
/// The IMU (and the wheel odometry) must arrive in time order. A sweep is registered
/// from the state of the previous one with the IMU received so far (beyond the last
/// sample the last sample is held), so give it the IMU up to its last point
/// (SweepEndTime) first; the wheel factor's speed is interpolated between the wheel
/// samples around that time, and held beyond the last one (RunLio gives it the next
/// sample too). In IMU mode the odometry starts once init_static_s of IMU data has come
/// with the robot standing still (gravity, roll, pitch and the biases, see the header);
/// sweeps before that are skipped, and while the robot moves the window slides on.
class LioOdometry {
 public:
  /// T_imu_lidar: the LiDAR's pose in the IMU (body) frame; T_base_imu: the IMU's in
  /// the base frame (the poses are reported for the base). Throws
  /// std::invalid_argument for invalid options.
  LioOdometry(const LioOptions& options, const opt::SE3& T_imu_lidar, const opt::SE3& T_base_imu);
  ~LioOdometry();
  LioOdometry(const LioOdometry&) = delete;
  LioOdometry& operator=(const LioOdometry&) = delete;

  /// One IMU sample (angular velocity and specific force in the IMU frame). Throws
  /// std::invalid_argument for a non-finite sample or one earlier than the last.
  void AddImu(const msg::Imu& imu);
  /// Wheel odometry: its twist's forward speed (linear x, in the base frame), for the
  /// wheel factor. Throws std::invalid_argument for a non-finite speed or a sample
  /// earlier than the last.
  void AddWheel(const msg::Odometry& odometry);
  /// Registers a sweep (points in the LiDAR frame, each at header.stamp_s + time_s;
  /// non-finite points are dropped). std::nullopt when it is skipped: before the IMU
  /// initialization, with no finite point, ending no later than the last one
  /// registered, or (the wheel factor on) before any wheel odometry has come.
  std::optional<LioEstimate> AddScan(const msg::PointCloud& sweep);
  /// IMU mode: the initialization from the IMU received so far (AddScan does it on its
  /// own once init_static_s of IMU has come; once done, a call does nothing). Throws
  /// std::runtime_error for no sample, fewer than 10 in the first init_static_s, or a
  /// start that is not static.
  void Initialize();
  bool initialized() const;

  /// The state at the last registered sweep (IMU frame in W; the velocity and the biases
  /// in IMU mode).
  const NavState& state() const;
  Eigen::Vector3d gravity_w() const;  ///< zero for lidar_only
  /// Every registered point (W), one per map voxel.
  std::vector<Eigen::Vector3d> Map() const;

 private:
  class Impl;
  std::unique_ptr<Impl> impl_;
};

/// The time of a sweep's last finite point (its stamp when it has none): when the
/// sweep is complete.
double SweepEndTime(const msg::PointCloud& sweep);

/// A recording for the batch run (RunLio): the messages of each sensor in time order.
struct LioSequence {
  std::vector<msg::Imu> imu;              ///< may be empty for lidar_only
  std::vector<msg::PointCloud> scans;     ///< the LiDAR's sweeps, with per-point time
  opt::SE3 T_imu_lidar;                   ///< extrinsics (body = IMU frame)
  opt::SE3 T_base_imu;                    ///< the trajectory is reported for the base frame
  std::vector<StampedPose> ground_truth;  ///< base in its world; may be empty
  std::vector<msg::Odometry> wheel;       ///< may be empty (no wheel factor)
};

struct LioResult {
  std::vector<StampedPose> trajectory;  ///< base frame in W, one per scan (at t_j)
  std::vector<Eigen::Vector3d> map;     ///< the whole registered map (W)
  int scans = 0;
  int degenerate_scans = 0;  ///< fewer than min_correspondences: kept the prediction
  /// Scans with at least one pose direction below degeneracy_threshold (kept at the
  /// prediction), and those directions summed over the scans.
  int remapped_scans = 0;
  int remapped_directions = 0;
  double mean_correspondences = 0.0;
  double mean_iterations = 0.0;
  double duration_s = 0.0;  ///< data time from the first scan's stamp to the last t_j
  ImuBias final_bias;
  /// Per scan (IMU mode with marginal_prior; else empty): the marginal standard deviations
  /// of the state carried into the next window, (rho, phi, v, b_g, b_a) in the tangent of
  /// the window (rho, phi in the body frame at t_j; v, b as their vectors).
  std::vector<Eigen::Matrix<double, 15, 1>> state_sigma;
  Eigen::Vector3d gravity_w = Eigen::Vector3d::Zero();  ///< zero for lidar_only
};

/// Runs the odometry (LioOdometry) over the sequence: each sweep after the IMU and wheel
/// samples up to its last point (and, before the first, the IMU's initialization
/// window). `progress` (scans done, scans), when given, is called after every scan.
/// Throws std::invalid_argument for invalid options,
/// std::runtime_error for a sequence it cannot run on (no scan; IMU mode: no IMU sample,
/// fewer than 10 in the first init_static_s, a start that is not static; a wheel factor
/// without wheel samples).
LioResult RunLio(const LioSequence& sequence, const LioOptions& options,
                 const std::function<void(size_t, size_t)>& progress = {});

/// The LiDAR's Gauss-Newton information on a pose T (6 x 6, in SE3Manifold's tangent:
/// T * Exp(xi), xi = (rho; phi) in the body frame): sum_k w_k J_k^T J_k for the residuals
/// r_k = n_k^T (T p_k - q_k) / sigma_m, J_k = n_k^T R [I, -[p_k]x] / sigma_m (points p_k in
/// the body frame, normals n_k in the world: unit for residuals at sigma_m; the LIO passes
/// the whitened n_k / sigma_k with sigma_m = 1, each residual at its own sigma_k,
/// PointPlaneSigma). `weights`
/// (the robust loss's rho') may be empty (all 1); otherwise one per point.
Eigen::Matrix<double, 6, 6> PointToPlaneInformation(const opt::SE3& T,
                                                    const std::vector<Eigen::Vector3d>& points,
                                                    const std::vector<Eigen::Vector3d>& normals,
                                                    double sigma_m,
                                                    const std::vector<double>& weights = {});

/// The standard deviation of a point-to-plane residual (lio.h step 4): ray is the point
/// less the LiDAR's origin, normal the plane's unit normal (any frame, the same for
/// both): sqrt(point_sigma_m^2 + (point_angular_sigma_rad |ray x normal|)^2).
double PointPlaneSigma(const Eigen::Vector3d& ray, const Eigen::Vector3d& normal,
                       const LioOptions& options);

/// The eigen-decomposition of a pose information matrix and its degenerate directions
/// (Zhang, Kaess & Singh, ICRA 2016, Sec. III-IV: the eigenvalues below a threshold).
struct PoseDegeneracy {
  Eigen::Matrix<double, 6, 1> eigenvalues = Eigen::Matrix<double, 6, 1>::Zero();  ///< ascending
  Eigen::Matrix<double, 6, 6> eigenvectors = Eigen::Matrix<double, 6, 6>::Identity();  ///< columns
  int degenerate = 0;  ///< how many of the first eigenvalues are below the threshold
  /// The well-observed directions: the last 6 - degenerate eigenvectors (orthonormal).
  Eigen::Matrix<double, 6, Eigen::Dynamic> Observed() const;
  /// The solution remapping of Zhang et al. (Eq. 11, with V_f^-1 = V_f^T): the part of a
  /// tangent update in the well-observed directions (the degenerate part dropped).
  Eigen::Matrix<double, 6, 1> Remap(const Eigen::Matrix<double, 6, 1>& update) const;
};

/// Throws std::invalid_argument for a non-finite or non-symmetric information, or a
/// negative or non-finite threshold (0: nothing is degenerate).
PoseDegeneracy AnalyzePoseDegeneracy(const Eigen::Matrix<double, 6, 6>& information,
                                     double threshold);

/// A Ceres manifold for an SE3Manifold pose block whose update is restricted to the span
/// of `observed` (6 x r, orthonormal columns, 1 <= r <= 6): x [+] d = x * Exp(observed d).
/// The LIO solves each scan on it (the degenerate directions stay at the prediction).
/// Caller owns it. Throws std::invalid_argument for a bad `observed`.
ceres::Manifold* NewSubspaceSE3Manifold(const Eigen::Matrix<double, 6, Eigen::Dynamic>& observed);

/// The vertical non-holonomic constraint (see the header) as a Ceres cost over (pose_j on
/// SE3Manifold, v_j): r = e_z^T R_IB^T (R_WI^T v_W + w_I x p_IB) / sigma_mps, the base's
/// vertical speed in its own frame (T_imu_base = (R_IB, p_IB), w_I the bias-corrected gyro
/// rate). Caller owns it. Throws std::invalid_argument for sigma_mps <= 0 or non-finite
/// inputs.
ceres::CostFunction* MakeVerticalVelocityFactor(const Eigen::Vector3d& omega_imu,
                                                const opt::SE3& T_imu_base, double sigma_mps);

/// The window's marginalization (marginal_prior, see the header), on the IMU alone: the
/// information (15 x 15, tangent (rho, phi, v, b_g, b_a): pose_j's SE3Manifold tangent, then
/// the vectors) of state j after a window over states i and j with the prior information
/// `prior_i` on state i (same tangent), the IMU factor of `pre`, the bias random walk over
/// pre.dt() and the LiDAR information `lidar_j` (6 x 6) on pose_j, linearized at i and j;
/// state i marginalized out (the Schur complement of its block of the Hessian). RunLio
/// does the same with its window's factors. Throws std::runtime_error for a non-finite
/// prior_i or lidar_j, or a window whose information on state i is not positive definite.
Eigen::Matrix<double, 15, 15> MarginalizeImuWindow(const Eigen::Matrix<double, 15, 15>& prior_i,
                                                   const NavState& i, const NavState& j,
                                                   const ImuPreintegration& pre,
                                                   const Eigen::Vector3d& gravity_w,
                                                   const Eigen::Matrix<double, 6, 6>& lidar_j);

struct LioMetrics {
  double ate_rmse_m = 0.0;
  double drift_percent = 0.0;
  double distance_m = 0.0;
  int associated = 0;  ///< estimated poses matched to the reference
};

/// The metrics of the header against the reference (std::invalid_argument when fewer
/// than 3 poses associate, or the reference path is shorter than 1 m).
LioMetrics EvaluateLio(const std::vector<StampedPose>& estimate,
                       const std::vector<StampedPose>& reference);

}  // namespace strnav::estimation
