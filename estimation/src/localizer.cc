#include "strnav/estimation/localizer.h"

#include <cmath>
#include <stdexcept>

#include <fmt/format.h>

namespace strnav::estimation {
namespace {

EkfOptions LocalEkfOptions() {
  EkfOptions o;
  o.two_d_mode = true;
  // Process noise per second, robot_localization's defaults for the planar variables.
  o.process_noise = EkfMatrix::Identity() * 1e-3;
  o.process_noise(kX, kX) = o.process_noise(kY, kY) = 0.05;
  o.process_noise(kYaw, kYaw) = 0.06;
  o.process_noise(kVx, kVx) = o.process_noise(kVy, kVy) = 0.025;
  o.process_noise(kVyaw, kVyaw) = 0.02;
  o.process_noise(kAx, kAx) = o.process_noise(kAy, kAy) = 0.01;
  o.initial_covariance = EkfMatrix::Identity() * 1e-9;
  return o;
}

}  // namespace

const params::Schema<LocalizerOptions>& LocalizerOptionsSchema() {
  using O = LocalizerOptions;
  using params::AboveUpTo;
  using params::Between;
  static const params::Schema<O> s =
      params::Schema<O>("localizer",
                        "The dual-layer localizer: the local EKF's measurement sigmas "
                        "and the map layer's schedule.")
          .Number("odom_speed_sigma_mps", &O::odom_speed_sigma_mps, "m/s", AboveUpTo(0.0, 100.0),
                  "wheel odometry's forward speed")
          .Number("odom_yaw_rate_sigma_radps", &O::odom_yaw_rate_sigma_radps, "rad/s",
                  AboveUpTo(0.0, 100.0), "wheel odometry's yaw rate")
          .Number("nonholonomic_sigma_mps", &O::nonholonomic_sigma_mps, "m/s",
                  AboveUpTo(0.0, 100.0), "the v_y = 0 pseudo-measurement")
          .Number("imu_yaw_rate_sigma_radps", &O::imu_yaw_rate_sigma_radps, "rad/s",
                  AboveUpTo(0.0, 100.0), "the gyro's yaw rate")
          .Bool("scan_odometry", &O::scan_odometry, "scan-to-scan ICP fused as a twist")
          .Integer("scan_odometry_every", &O::scan_odometry_every, 1, 1000,
                   "match every k-th scan to the k-th before it")
          .Number("scan_odometry_sigma_mps", &O::scan_odometry_sigma_mps, "m/s",
                  AboveUpTo(0.0, 100.0), "scan odometry's linear velocity")
          .Number("scan_odometry_sigma_radps", &O::scan_odometry_sigma_radps, "rad/s",
                  AboveUpTo(0.0, 100.0), "scan odometry's yaw rate")
          .Number("gate_sigmas", &O::gate_sigmas, "", Between(0.0, 1e6),
                  "Mahalanobis gate on odometry and IMU (0: none)")
          .Number("map_period_s", &O::map_period_s, "s", AboveUpTo(0.0, 3600.0),
                  "the map layer matches a scan at most this often")
          .Number("lost_after_s", &O::lost_after_s, "s", AboveUpTo(0.0, 3600.0),
                  "no usable match for this long: lost")
          .Number("min_range_m", &O::min_range_m, "m", Between(0.0, 1000.0),
                  "closer returns are dropped")
          .Number("max_range_m", &O::max_range_m, "m", AboveUpTo(0.0, 1000.0),
                  "farther returns are dropped")
          .Integer("beam_stride", &O::beam_stride, 1, 10000, "use every k-th beam")
          .Rule([](const O& o) -> std::string {
            return o.min_range_m < o.max_range_m ? "" : "min_range_m: must be < max_range_m";
          });
  return s;
}

void ValidateLocalizerOptions(const LocalizerOptions& o) { LocalizerOptionsSchema().Validate(o); }

MapMatch MatchOnMap(const DistanceGrid& field, const std::vector<Eigen::Vector2d>& points,
                    const opt::SE2& prediction, const ScanToMapOptions& options) {
  const ScanToMapResult r = MatchScanToMap(field, points, prediction, options);
  MapMatch out;
  out.usable = r.usable();
  out.T_map_scan = r.T_map_laser;
  out.covariance = r.covariance;
  out.inlier_fraction = r.inlier_fraction;
  out.status = ScanToMapStatusName(r.status);
  return out;
}

const char* ToString(LocalizationStatus s) {
  switch (s) {
    case LocalizationStatus::kTracking:
      return "tracking";
    case LocalizationStatus::kLost:
      return "lost";
  }
  return "?";
}

DualLayerLocalizer::DualLayerLocalizer(const opt::SE2& T_map_base0, MapMatcher matcher,
                                       const LocalizerOptions& options)
    : o_(options), matcher_(std::move(matcher)), ekf_(LocalEkfOptions()), T_map_odom_(T_map_base0) {
  ValidateLocalizerOptions(o_);
}

opt::SE2 DualLayerLocalizer::T_odom_base() const {
  const EkfVector& x = ekf_.state();
  return opt::SE2(x(kX), x(kY), x(kYaw));
}

void DualLayerLocalizer::AddOdometry(const msg::Odometry& odometry) {
  const double t_s = odometry.header.stamp_s;
  const double v_mps = odometry.linear_velocity_mps.x();
  const double yaw_rate_radps = odometry.angular_velocity_radps.z();
  if (!std::isfinite(t_s) || !std::isfinite(v_mps) || !std::isfinite(yaw_rate_radps)) return;
  EkfMeasurement m;
  m.t_s = t_s;
  m.mask[kVx] = m.mask[kVy] = m.mask[kVyaw] = true;
  m.z(kVx) = v_mps;
  m.z(kVy) = 0.0;  // non-holonomic: the rear axle does not slide sideways
  m.z(kVyaw) = yaw_rate_radps;
  m.R(kVx, kVx) = o_.odom_speed_sigma_mps * o_.odom_speed_sigma_mps;
  m.R(kVy, kVy) = o_.nonholonomic_sigma_mps * o_.nonholonomic_sigma_mps;
  m.R(kVyaw, kVyaw) = o_.odom_yaw_rate_sigma_radps * o_.odom_yaw_rate_sigma_radps;
  m.mahalanobis_threshold = o_.gate_sigmas;
  gated_ += !ekf_.Process(m);
}

void DualLayerLocalizer::AddImu(const msg::Imu& imu, const Eigen::Quaterniond& q_base_imu) {
  const double t_s = imu.header.stamp_s;
  const double yaw_rate_radps = (q_base_imu * imu.angular_velocity_radps).z();
  if (!std::isfinite(t_s) || !std::isfinite(yaw_rate_radps)) return;
  EkfMeasurement m;
  m.t_s = t_s;
  m.mask[kVyaw] = true;
  m.z(kVyaw) = yaw_rate_radps;
  m.R(kVyaw, kVyaw) = o_.imu_yaw_rate_sigma_radps * o_.imu_yaw_rate_sigma_radps;
  m.sensor = 1;
  m.mahalanobis_threshold = o_.gate_sigmas;
  gated_ += !ekf_.Process(m);
}

void DualLayerLocalizer::Update(double t_s) {
  // The clock of lost_after_s starts at the first update (stamps may be absolute times).
  if (!updated_ && matches_ == 0) last_match_s_ = t_s;
  updated_ = true;
  if (matcher_ && t_s - last_match_s_ > o_.lost_after_s) status_ = LocalizationStatus::kLost;
}

// Scan odometry: the current scan against the previous one from the EKF's motion
// between them (MatchScans, point-to-line ICP); an accepted match's increment
// T_prev_cur over the interval is fused as the body twist Log(T_prev_cur) / dt.
void DualLayerLocalizer::ScanOdometry(double t_ref) {
  const opt::SE2 pose = T_odom_base();
  if (prev_scan_ && t_ref > prev_scan_t_ + 1e-3 && points_.size() >= 30) {
    const opt::SE2 guess = prev_scan_pose_.Inverse() * pose;
    const ScanMatchResult m = MatchScans(*prev_scan_, points_, guess);
    if (m.accepted()) {
      const double dt = t_ref - prev_scan_t_;
      const opt::SE2::Tangent twist = m.T_ref_cur.Log() / dt;
      EkfMeasurement z;
      z.t_s = t_ref;
      z.mask[kVx] = z.mask[kVy] = z.mask[kVyaw] = true;
      z.z(kVx) = twist(0);
      z.z(kVy) = twist(1);
      z.z(kVyaw) = twist(2);
      z.R(kVx, kVx) = z.R(kVy, kVy) = o_.scan_odometry_sigma_mps * o_.scan_odometry_sigma_mps;
      z.R(kVyaw, kVyaw) = o_.scan_odometry_sigma_radps * o_.scan_odometry_sigma_radps;
      z.mahalanobis_threshold = o_.gate_sigmas;
      z.sensor = 2;
      if (ekf_.Process(z)) {
        ++scan_updates_;
      } else {
        ++gated_;
      }
    }
  }
  if (points_.size() >= 30) {
    prev_scan_ = std::make_unique<ScanReference>(points_, 0.3, 0.5);
    prev_scan_pose_ = T_odom_base();
    prev_scan_t_ = t_ref;
  }
}

std::optional<MapMatch> DualLayerLocalizer::AddScan(const msg::LaserScan& scan,
                                                    const opt::SE2& T_base_laser) {
  const double scan_t_s = scan.header.stamp_s;
  const double t_ref = ekf_.initialized() ? ekf_.time_s() : scan_t_s;
  const bool map_due = matcher_ && t_ref - last_attempt_s_ >= o_.map_period_s - 1e-9;
  const bool odometry_due = o_.scan_odometry && scans_++ % o_.scan_odometry_every == 0;
  if (!std::isfinite(scan_t_s) || (!map_due && !odometry_due)) return std::nullopt;
  // Deskew (constant twist over the sweep): beam i, measured at t_i, is moved into the
  // base frame at t_ref, T_ref_i = Exp((t_i - t_ref) [v_x, v_y, w]).
  const EkfVector& x = ekf_.state();
  const opt::SE2::Tangent twist(x(kVx), x(kVy), x(kVyaw));
  points_.clear();
  for (size_t i = 0; i < scan.ranges_m.size(); i += static_cast<size_t>(o_.beam_stride)) {
    const double r = scan.ranges_m[i];
    if (!std::isfinite(r) || r < o_.min_range_m || r > o_.max_range_m || r < scan.range_min_m ||
        r >= scan.range_max_m) {
      continue;
    }
    const double a = scan.angle_min_rad + static_cast<double>(i) * scan.angle_increment_rad;
    const double t_i = scan_t_s + static_cast<double>(i) * scan.time_increment_s;
    const opt::SE2 T_ref_i = opt::SE2::Exp((t_i - t_ref) * twist);
    points_.push_back(T_ref_i * (T_base_laser * Eigen::Vector2d(r * std::cos(a), r * std::sin(a))));
  }
  if (odometry_due) ScanOdometry(t_ref);
  if (!map_due) return std::nullopt;
  last_attempt_s_ = t_ref;
  const opt::SE2 T_odom_base_ref = T_odom_base();
  const opt::SE2 prediction = T_map_odom_ * T_odom_base_ref;
  MapMatch match = matcher_(points_, prediction);
  match.correction = opt::SE2();
  if (match.usable) {
    match.correction = prediction.Inverse() * match.T_map_scan;
    T_map_odom_ = match.T_map_scan * T_odom_base_ref.Inverse();
    last_match_s_ = t_ref;
    status_ = LocalizationStatus::kTracking;
    ++matches_;
  } else {
    ++rejected_;
  }
  Update(t_ref);
  return match;
}

}  // namespace strnav::estimation
