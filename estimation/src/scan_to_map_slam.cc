#include "strnav/estimation/scan_to_map_slam.h"

#include <cmath>
#include <stdexcept>
#include <string>
#include <unordered_set>

#include "strnav/estimation/scan_matching.h"  // ScanToPoints

namespace strnav::estimation {
namespace {

using opt::SE2;

SE2 ToSE2(const Pose2D& p) { return SE2(p.x_m, p.y_m, p.theta_rad); }

StampedPose ToStamped(double t, const SE2& T) {
  StampedPose p;
  p.t_s = t;
  p.position = Eigen::Vector3d(T.x(), T.y(), 0.0);
  p.orientation = Eigen::Quaterniond(Eigen::AngleAxisd(T.angle(), Eigen::Vector3d::UnitZ()));
  return p;
}

// One point per voxel_m cell, the first in beam order (all for voxel_m <= 0).
std::vector<Eigen::Vector2d> Thin(const std::vector<Eigen::Vector2d>& points, double voxel_m) {
  if (!(voxel_m > 0.0)) return points;
  std::unordered_set<long long> seen;
  std::vector<Eigen::Vector2d> out;
  out.reserve(points.size());
  for (const Eigen::Vector2d& p : points) {
    const auto ix = static_cast<long long>(std::floor(p.x() / voxel_m));
    const auto iy = static_cast<long long>(std::floor(p.y() / voxel_m));
    if (seen.insert((ix << 32) ^ (iy & 0xffffffffLL)).second) out.push_back(p);
  }
  return out;
}

// The tracking loop shared by online mapping (mapper != nullptr) and localization in a
// fixed field (mapper == nullptr, `fixed` used).
ScanToMapSlamResult Track(const CarmenLog& log, const SE2& T_map_robot0,
                          const ScanToMapSlamOptions& o, OccupancyMapper* mapper,
                          const DistanceGrid* fixed) {
  ScanToMapSlamResult out;
  if (log.scans.empty()) return out;
  SE2 T_map_robot = T_map_robot0;
  SE2 last_insert;
  bool have_insert = false;
  double inlier_sum = 0.0;
  for (size_t k = 0; k < log.scans.size(); ++k) {
    const CarmenLaserScan& cur = log.scans[k];
    const SE2 T_robot_laser = ToSE2(cur.odom_pose).Inverse() * ToSE2(cur.laser_pose);
    if (k > 0) {
      const SE2 increment = ToSE2(log.scans[k - 1].odom_pose).Inverse() * ToSE2(cur.odom_pose);
      T_map_robot = T_map_robot * increment;  // the prediction
    }
    const std::vector<Eigen::Vector2d> points = ScanToPoints(cur, o.max_range_m);
    const DistanceGrid& field = mapper != nullptr ? mapper->field() : *fixed;
    Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
    bool used = false;
    bool insertable = k == 0;
    if (k > 0 || mapper == nullptr) {
      const ScanToMapResult m =
          MatchScanToMap(field, Thin(points, o.match_voxel_m), T_map_robot * T_robot_laser, o.match);
      if (m.usable()) {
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
    out.trajectory.push_back(ToStamped(cur.ipc_timestamp_s, T_map_robot));
    out.covariances.push_back(covariance);
  }
  const int used = out.accepted + out.degenerate;
  out.mean_inlier_fraction = used > 0 ? inlier_sum / used : 0.0;
  return out;
}

}  // namespace

void ValidateScanToMapSlamOptions(const ScanToMapSlamOptions& o) {
  ValidateScanToMapOptions(o.match);
  ValidateGridMapOptions(o.map);
  if (!(o.max_range_m > 0.0) || !std::isfinite(o.max_range_m)) {
    throw std::invalid_argument("ScanToMapSlamOptions::max_range_m = " +
                                std::to_string(o.max_range_m) + " must be finite and > 0");
  }
  if (!(o.insert_distance_m >= 0.0) || !(o.insert_angle_rad >= 0.0) ||
      !(o.match_voxel_m >= 0.0)) {
    throw std::invalid_argument(
        "ScanToMapSlamOptions::insert_distance_m / insert_angle_rad / match_voxel_m must be >= "
        "0");
  }
}

ScanToMapSlamResult RunScanToMapSlam(const CarmenLog& log, const ScanToMapSlamOptions& options) {
  ValidateScanToMapSlamOptions(options);
  OccupancyMapper mapper(options.map);
  const SE2 T0 = log.scans.empty() ? SE2() : ToSE2(log.scans[0].odom_pose);
  ScanToMapSlamResult out = Track(log, T0, options, &mapper, nullptr);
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
