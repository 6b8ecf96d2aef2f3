#include "strnav/estimation/localizer_bag.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <tuple>

#include "bag_screen.h"
#include "strnav/estimation/bag_reader.h"
#include "strnav/estimation/kitti_io.h"

namespace strnav::estimation {
namespace {

// The mount of a sensor frame (identity for the base frame itself).
Eigen::Isometry3d MountOf(const BagReader& bag, const std::string& base, const std::string& frame) {
  if (frame.empty() || frame == base) return Eigen::Isometry3d::Identity();
  if (const auto T = bag.Mount(frame)) return *T;
  throw std::runtime_error(bag.path() + ": no transform " + base + " -> " + frame +
                           " in /tf_static or /tf");
}

template <typename M>
void CheckStamps(const std::vector<M>& messages, const std::string& bag, const std::string& topic) {
  for (size_t i = 0; i < messages.size(); ++i) {
    const double t = messages[i].header.stamp_s;
    if (!std::isfinite(t) || t < 0.0) {
      throw std::runtime_error(bag + ": " + topic + ": message " + std::to_string(i) +
                               " has an invalid stamp");
    }
    if (i > 0 && t < messages[i - 1].header.stamp_s) {
      throw std::runtime_error(bag + ": " + topic + ": message " + std::to_string(i) +
                               " goes back in time (" + std::to_string(t) + " s after " +
                               std::to_string(messages[i - 1].header.stamp_s) + " s)");
    }
  }
}

opt::SE2 Planar(const Eigen::Isometry3d& T) {
  const Eigen::Vector3d x = T.linear().col(0);
  return opt::SE2(T.translation().x(), T.translation().y(), std::atan2(x.y(), x.x()));
}

}  // namespace

LocalizerBagRun RunLocalizerOnBag(const std::string& bag_path, const planning::OccupancyGrid& map,
                                  const LocalizerBagOptions& o) {
  ValidateLocalizerOptions(o.localizer);
  ValidateScanToMapOptions(o.matcher);
  if (!(o.field_truncation_m > 0.0 && o.field_truncation_m <= 100.0)) {
    throw std::invalid_argument("localize: field_truncation_m must be within (0, 100] m");
  }
  const BagReader bag(bag_path);
  LocalizerBagRun run;
  screen::Skipped skipped;
  std::vector<double> record;
  // Keeps the messages whose stamp lies near their record time and whose values
  // `problem` finds usable; the others are left out and counted.
  auto screened = [&](auto all, const std::string& topic, const auto& problem) {
    decltype(all) kept;
    for (size_t i = 0; i < all.size(); ++i) {
      std::string why = screen::Stamp(all[i].header.stamp_s, record[i]);
      if (why.empty()) why = problem(all[i]);
      if (why.empty()) {
        kept.push_back(std::move(all[i]));
      } else {
        skipped.Add(topic, i, why);
      }
    }
    return kept;
  };
  const auto scan_problem = [](const msg::LaserScan& m) {
    // Ranges that are NaN or infinite are no returns (REP 117); the beams' geometry must be.
    for (const auto& [what, value, limit, unit] :
         {std::tuple{"angle_min", m.angle_min_rad, 2 * M_PI, "rad"},
          std::tuple{"angle_increment", m.angle_increment_rad, 2 * M_PI, "rad"},
          std::tuple{"time_increment", m.time_increment_s, 1.0, "s"},
          std::tuple{"range_min", m.range_min_m, 1e4, "m"},
          std::tuple{"range_max", m.range_max_m, 1e4, "m"}}) {
      if (std::string why = screen::Within(what, value, limit, unit); !why.empty()) return why;
    }
    return std::string();
  };
  const auto odometry_problem = [](const msg::Odometry& m) {
    std::string why =
        screen::Within("speed", m.linear_velocity_mps.x(), screen::kMaxSpeed_mps, "m/s");
    if (why.empty())
      why =
          screen::Within("yaw rate", m.angular_velocity_radps.z(), screen::kMaxRate_radps, "rad/s");
    return why;
  };
  std::vector<msg::LaserScan> scans =
      screened(bag.ReadLaserScans(o.scan_topic, &record), o.scan_topic, scan_problem);
  if (scans.empty()) throw std::runtime_error(bag_path + ": " + o.scan_topic + ": no scan");
  std::vector<msg::Odometry> odometry =
      screened(bag.ReadOdometry(o.odom_topic, &record), o.odom_topic, odometry_problem);
  std::vector<msg::Imu> imu;
  if (!o.imu_topic.empty() && bag.HasTopic(o.imu_topic)) {
    imu = screened(bag.ReadImu(o.imu_topic, &record), o.imu_topic, [](const msg::Imu& m) {
      return screen::Within("angular rate", m.angular_velocity_radps.stableNorm(),
                            screen::kMaxRate_radps, "rad/s");
    });
  }
  std::vector<msg::Odometry> truth;
  if (!o.truth_topic.empty() && bag.HasTopic(o.truth_topic)) {
    truth = screened(
        bag.ReadOdometry(o.truth_topic, &record), o.truth_topic, [](const msg::Odometry& m) {
          return screen::Within("a coordinate", screen::Largest(m.T_frame_child.translation()),
                                screen::kMaxPosition_m, "m");
        });
  }
  run.skipped = skipped.count;
  run.first_skipped = skipped.first;
  CheckStamps(scans, bag_path, o.scan_topic);
  CheckStamps(odometry, bag_path, o.odom_topic);
  CheckStamps(imu, bag_path, o.imu_topic);
  CheckStamps(truth, bag_path, o.truth_topic);

  for (const msg::Odometry& m : truth)
    run.truth.push_back(FromIsometry(m.header.stamp_s, m.T_frame_child));
  run.start =
      o.start ? *o.start : (truth.empty() ? opt::SE2() : Planar(truth.front().T_frame_child));
  const opt::SE2 T_base_laser = Planar(MountOf(bag, o.base_frame, scans.front().header.frame_id));
  const Eigen::Matrix3d R_base_imu =
      imu.empty()
          ? Eigen::Matrix3d::Identity()
          : Eigen::Matrix3d(MountOf(bag, o.base_frame, imu.front().header.frame_id).linear());
  const Eigen::Quaterniond q_base_imu(R_base_imu);

  // Times relative to the first message, as the localizer's clock starts at 0.
  double t0 = scans.front().header.stamp_s;
  if (!odometry.empty()) t0 = std::min(t0, odometry.front().header.stamp_s);
  if (!imu.empty()) t0 = std::min(t0, imu.front().header.stamp_s);
  if (!truth.empty()) t0 = std::min(t0, truth.front().header.stamp_s);

  const DistanceGrid field = DistanceGrid::FromOccupancyGrid(map, o.field_truncation_m);
  const ScanToMapOptions matcher_options = o.matcher;
  MapMatcher matcher = [&field, matcher_options](const std::vector<Eigen::Vector2d>& points,
                                                 const opt::SE2& prediction) {
    return MatchOnMap(field, points, prediction, matcher_options);
  };
  DualLayerLocalizer localizer(run.start, matcher, o.localizer);

  // Merge the three streams by stamp (odometry, then IMU, then the scan at equal times).
  struct Event {
    double t;
    int kind;  // 0 odometry, 1 IMU, 2 scan
    size_t index;
  };
  std::vector<Event> events;
  events.reserve(odometry.size() + imu.size() + scans.size());
  for (size_t i = 0; i < odometry.size(); ++i) events.push_back({odometry[i].header.stamp_s, 0, i});
  for (size_t i = 0; i < imu.size(); ++i) events.push_back({imu[i].header.stamp_s, 1, i});
  for (size_t i = 0; i < scans.size(); ++i) events.push_back({scans[i].header.stamp_s, 2, i});
  std::stable_sort(events.begin(), events.end(), [](const Event& a, const Event& b) {
    return a.t != b.t ? a.t < b.t : a.kind < b.kind;
  });
  for (const Event& e : events) {
    if (e.kind == 0) {
      msg::Odometry m = odometry[e.index];
      m.header.stamp_s -= t0;
      localizer.AddOdometry(m);
      ++run.odometry;
    } else if (e.kind == 1) {
      msg::Imu m = imu[e.index];
      m.header.stamp_s -= t0;
      localizer.AddImu(m, q_base_imu);
      ++run.imu;
    } else {
      msg::LaserScan s = scans[e.index];
      s.header.stamp_s -= t0;
      const std::optional<MapMatch> r = localizer.AddScan(s, T_base_laser);
      localizer.Update(s.header.stamp_s);
      LocalizerHealth h;
      h.t_s = e.t;
      h.matched = r.has_value();
      if (r) {
        h.usable = r->usable;
        h.inlier_fraction = r->inlier_fraction;
        h.correction_m = r->correction_m();
        h.status = r->status;
      }
      h.lost = localizer.status() == LocalizationStatus::kLost;
      run.health.push_back(h);
      const opt::SE2 T = localizer.T_map_base();
      run.trajectory.push_back(FromIsometry(e.t, msg::PlanarPose(T.x(), T.y(), T.angle())));
      ++run.scans;
    }
  }
  run.matches = localizer.matches();
  run.rejected = localizer.rejected();
  run.gated = localizer.gated();
  run.duration_s = scans.back().header.stamp_s - scans.front().header.stamp_s;
  return run;
}

}  // namespace strnav::estimation
