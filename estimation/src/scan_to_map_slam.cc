#include "strnav/estimation/scan_to_map_slam.h"

#include <algorithm>
#include <cmath>
#include <optional>
#include <stdexcept>
#include <string>
#include <unordered_set>

#include "scan2d_common.h"
#include "strnav/estimation/scan_matching.h"  // ScanToPoints

namespace strnav::estimation {
namespace {

using opt::SE2;

using internal::ToSE2;

// One point per voxel_m cell, the first in beam order (all for voxel_m <= 0).
std::vector<Eigen::Vector2d> Thin(const std::vector<Eigen::Vector2d>& points, double voxel_m) {
  if (!(voxel_m > 0.0)) return points;
  std::unordered_set<long long> seen;
  std::vector<Eigen::Vector2d> out;
  out.reserve(points.size());
  for (const Eigen::Vector2d& p : points) {
    const auto ix = static_cast<long long>(std::floor(p.x() / voxel_m));
    const auto iy = static_cast<long long>(std::floor(p.y() / voxel_m));
    if (seen.insert(internal::CellKey(ix, iy)).second) out.push_back(p);
  }
  return out;
}

// The tracking loop shared by online mapping (mapper != nullptr) and localization in a
// fixed field (mapper == nullptr, `fixed` used).
// With `fusion`, the prediction and the pose come from the EKF (RunEkfScanToMapSlam).
ScanToMapSlamResult Track(const CarmenLog& log, const SE2& T_map_robot0,
                          const ScanToMapSlamOptions& o, OccupancyMapper* mapper,
                          const DistanceGrid* fixed, const EkfSlamOptions* fusion = nullptr) {
  ScanToMapSlamResult out;
  if (log.scans.empty()) return out;
  SE2 T_map_robot = T_map_robot0;
  SE2 last_insert;
  bool have_insert = false;
  double inlier_sum = 0.0;
  std::optional<Ekf> ekf;
  if (fusion != nullptr) {
    ekf.emplace(fusion->ekf);
    EkfMeasurement init;  // the first pose, at rest
    init.t_s = log.scans[0].ipc_timestamp_s;
    init.z(kX) = T_map_robot.x();
    init.z(kY) = T_map_robot.y();
    init.z(kYaw) = T_map_robot.angle();
    for (const int i : {kX, kY, kYaw, kVx, kVy, kVyaw}) {
      init.mask[static_cast<size_t>(i)] = true;
      init.R(i, i) = 1e-9;
    }
    ekf->Process(init);
  }
  auto ekf_pose = [&] { return SE2(ekf->state()(kX), ekf->state()(kY), ekf->state()(kYaw)); };
  for (size_t k = 0; k < log.scans.size(); ++k) {
    if (o.progress && ((k + 1) % 100 == 0 || k + 1 == log.scans.size()))
      (*o.progress)(k + 1, log.scans.size());
    const CarmenLaserScan& cur = log.scans[k];
    const SE2 T_robot_laser = ToSE2(cur.odom_pose).Inverse() * ToSE2(cur.laser_pose);
    if (k > 0) {
      const SE2 increment = ToSE2(log.scans[k - 1].odom_pose).Inverse() * ToSE2(cur.odom_pose);
      if (ekf) {
        // The odometry over (t_k-1, t_k] as body velocities at t_k-1, then the
        // filter's prediction to t_k. The filter keeps its own clock: the logs'
        // timestamps are not monotonic (Intel's go back by up to 0.9 s), so an
        // interval is at least 10 ms (the increment, v dt, is exact either way).
        const double dt = std::max(cur.ipc_timestamp_s - log.scans[k - 1].ipc_timestamp_s, 0.01);
        EkfMeasurement v;
        v.t_s = ekf->time_s();
        v.z(kVx) = increment.x() / dt;
        v.z(kVy) = increment.y() / dt;
        v.z(kVyaw) = increment.angle() / dt;
        v.mask[kVx] = v.mask[kVy] = v.mask[kVyaw] = true;
        v.R(kVx, kVx) = v.R(kVy, kVy) = fusion->odom_sigma_mps * fusion->odom_sigma_mps;
        v.R(kVyaw, kVyaw) = fusion->odom_sigma_radps * fusion->odom_sigma_radps;
        ekf->Process(v);
        ekf->PredictTo(v.t_s + dt);
        T_map_robot = ekf_pose();
      } else {
        T_map_robot = T_map_robot * increment;  // the prediction
      }
    }
    const std::vector<Eigen::Vector2d> points = ScanToPoints(cur, o.max_range_m);
    const DistanceGrid& field = mapper != nullptr ? mapper->field() : *fixed;
    Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
    bool used = false;
    bool insertable = k == 0;
    if (k > 0 || mapper == nullptr) {
      const ScanToMapResult m = MatchScanToMap(field, Thin(points, o.match_voxel_m),
                                               T_map_robot * T_robot_laser, o.match);
      if (m.usable() && ekf) {
        // The laser's pose measured, as the robot's: x, y, yaw of T_map_laser T_laser_robot,
        // with the match covariance (of the laser's pose; the mounting's lever arm is
        // small next to the inflation) inflated and floored.
        const SE2 measured = m.T_map_laser * T_robot_laser.Inverse();
        EkfMeasurement z;
        z.t_s = ekf->time_s();
        z.z(kX) = measured.x();
        z.z(kY) = measured.y();
        z.z(kYaw) = measured.angle();
        z.mask[kX] = z.mask[kY] = z.mask[kYaw] = true;
        Eigen::Matrix3d R = m.covariance * fusion->scan_covariance_scale;
        R(0, 0) = std::max(R(0, 0), fusion->min_scan_sigma_m * fusion->min_scan_sigma_m);
        R(1, 1) = std::max(R(1, 1), fusion->min_scan_sigma_m * fusion->min_scan_sigma_m);
        R(2, 2) = std::max(R(2, 2), fusion->min_scan_sigma_rad * fusion->min_scan_sigma_rad);
        const int idx[3] = {kX, kY, kYaw};
        for (int a = 0; a < 3; ++a)
          for (int b = 0; b < 3; ++b) z.R(idx[a], idx[b]) = R(a, b);
        ekf->Process(z);
        T_map_robot = ekf_pose();
        const EkfMatrix& P = ekf->covariance();
        for (int a = 0; a < 3; ++a)
          for (int b = 0; b < 3; ++b) covariance(a, b) = P(idx[a], idx[b]);
        inlier_sum += m.inlier_fraction;
        used = true;
        m.accepted() ? ++out.accepted : ++out.degenerate;
      } else if (m.usable()) {
        T_map_robot = m.T_map_laser * T_robot_laser.Inverse();
        covariance = m.covariance;
        inlier_sum += m.inlier_fraction;
        used = true;
        m.accepted() ? ++out.accepted : ++out.degenerate;
      } else {
        ++out.rejected;
        if (m.status == ScanToMapStatus::kLowScore) ++out.low_score;
        if (m.status == ScanToMapStatus::kDiverged) ++out.diverged;
        insertable = o.insert_low_score && m.status == ScanToMapStatus::kLowScore;
      }
    }
    if (mapper != nullptr) {
      const SE2 moved = have_insert ? last_insert.Inverse() * T_map_robot : SE2();
      const bool far = !have_insert || moved.translation().norm() >= o.insert_distance_m ||
                       std::abs(moved.angle()) >= o.insert_angle_rad;
      if (far && (used || insertable)) {
        mapper->Insert(T_map_robot * T_robot_laser, points);
        last_insert = T_map_robot;
        have_insert = true;
        ++out.inserted;
      }
    }
    out.trajectory.push_back(internal::ToStampedPose(cur.ipc_timestamp_s, T_map_robot));
    out.covariances.push_back(covariance);
  }
  const int used = out.accepted + out.degenerate;
  out.mean_inlier_fraction = used > 0 ? inlier_sum / used : 0.0;
  return out;
}

}  // namespace

void ValidateScanToMapSlamOptions(const ScanToMapSlamOptions& o) {
  ScanToMapSlamOptionsSchema().Validate(o);
}

ScanToMapSlamResult RunScanToMapSlam(const CarmenLog& log, const ScanToMapSlamOptions& options) {
  ValidateScanToMapSlamOptions(options);
  OccupancyMapper mapper(options.map);
  const SE2 T0 = log.scans.empty() ? SE2() : ToSE2(log.scans[0].odom_pose);
  ScanToMapSlamResult out = Track(log, T0, options, &mapper, nullptr);
  out.map = mapper.ToOccupancyGrid();
  return out;
}

EkfOptions EkfSlamOptions::DefaultEkfSlamFilter() {
  EkfOptions o;
  o.two_d_mode = true;
  // robot_localization's default process_noise_covariance diagonal (ekf.yaml) for the
  // pose; the velocities free to change between scans (the odometry measures them
  // anew over each interval, so they follow it and carry its noise into the pose);
  // no noise on the accelerations, which no sensor here measures: with noise they
  // would pick up the velocity innovations and be extrapolated over the logs' gaps
  // (Intel has scan intervals of up to 3.5 s).
  const double q[kEkfStateSize] = {0.05, 0.05, 0.06, 0.03,  0.03, 0.06, 100.0, 100.0,
                                   0.04, 0.01, 0.01, 100.0, 0.0,  0.0,  0.0};
  o.process_noise = EkfMatrix::Zero();
  for (int i = 0; i < kEkfStateSize; ++i) o.process_noise(i, i) = q[i];
  o.initial_covariance = EkfMatrix::Identity() * 1e-9;
  return o;
}

void ValidateEkfSlamOptions(const EkfSlamOptions& o) { EkfSlamOptionsSchema().Validate(o); }

ScanToMapSlamResult RunEkfScanToMapSlam(const CarmenLog& log, const EkfSlamOptions& options) {
  ValidateEkfSlamOptions(options);
  OccupancyMapper mapper(options.slam.map);
  const SE2 T0 = log.scans.empty() ? SE2() : ToSE2(log.scans[0].odom_pose);
  ScanToMapSlamResult out = Track(log, T0, options.slam, &mapper, nullptr, &options);
  out.map = mapper.ToOccupancyGrid();
  return out;
}

ScanToMapSlamResult LocalizeInMap(const CarmenLog& log, const planning::OccupancyGrid& map,
                                  const SE2& T_map_robot0, const ScanToMapSlamOptions& options) {
  ValidateScanToMapSlamOptions(options);
  const DistanceGrid field = DistanceGrid::FromOccupancyGrid(map, options.map.truncation_m);
  return Track(log, T_map_robot0, options, nullptr, &field);
}

}  // namespace strnav::estimation
