#include "strnav/estimation/scan_matching.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "../planning/data_dir.h"
#include "scan_sim.h"
#include "strnav/estimation/metrics.h"

namespace strnav::estimation {
namespace {

using opt::SE2;
using testing::kDeg;
using testing::kPi;
using testing::RayCast;
using testing::Room;
using testing::Segment;

ScanReference Reference(const CarmenLaserScan& scan, const ScanMatchOptions& o = {}) {
  return ScanReference(ScanToPoints(scan, 80.0), o.normal_radius_m, o.initial_max_distance_m);
}

TEST(ScanMatchOptions, InvalidOptionsNameTheField) {
  auto message = [](const ScanMatchOptions& o) {
    try {
      ValidateScanMatchOptions(o);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_EQ(message({}), "");
  ScanMatchOptions o;
  o.outer_iterations = 0;
  EXPECT_NE(message(o).find("outer_iterations"), std::string::npos);
  o = {};
  o.inner_iterations = 0;
  EXPECT_NE(message(o).find("inner_iterations"), std::string::npos);
  o = {};
  o.min_correspondences = 2;
  EXPECT_NE(message(o).find("min_correspondences"), std::string::npos);
  o = {};
  o.huber_m = -1.0;
  EXPECT_NE(message(o).find("huber_m"), std::string::npos);
  o = {};
  o.point_sigma_m = std::nan("");
  EXPECT_NE(message(o).find("point_sigma_m"), std::string::npos);
  o = {};
  o.distance_shrink = 1.5;
  EXPECT_NE(message(o).find("distance_shrink"), std::string::npos);
  o = {};
  o.max_jump_rad = 0.0;
  EXPECT_NE(message(o).find("max_jump_rad"), std::string::npos);
  ScanOdometryOptions so;
  so.max_range_m = 0.0;
  EXPECT_THROW(ValidateScanOdometryOptions(so), std::invalid_argument);
  so = {};
  so.keyframe_angle_rad = -1.0;
  EXPECT_THROW(ValidateScanOdometryOptions(so), std::invalid_argument);
  so = {};
  so.match.prior_sigma_rad = 0.0;
  EXPECT_THROW(ValidateScanOdometryOptions(so), std::invalid_argument);
}

TEST(ScanToPoints, DropsMaxRangeAndConvertsAngles) {
  CarmenLaserScan scan;
  scan.angle_min_rad = -kPi / 2;
  scan.angle_increment_rad = kPi / 2;
  scan.ranges_m = {1.0, 81.91, 2.0};
  const auto points = ScanToPoints(scan, 80.0);
  ASSERT_EQ(points.size(), 2u);
  EXPECT_NEAR(points[0].x(), 0.0, 1e-12);
  EXPECT_NEAR(points[0].y(), -1.0, 1e-12);
  EXPECT_NEAR(points[1].x(), 0.0, 1e-12);
  EXPECT_NEAR(points[1].y(), 2.0, 1e-12);
}

TEST(MatchScans, RecoversKnownDisplacementInRoom) {
  const auto walls = Room();
  const SE2 T_w_ref(-1.0, -0.5, 0.2);
  const SE2 T_ref_cur_true(0.25, -0.08, 4.0 * kDeg);
  const SE2 T_w_cur = T_w_ref * T_ref_cur_true;
  const ScanReference ref = Reference(RayCast(walls, T_w_ref));
  const auto cur = ScanToPoints(RayCast(walls, T_w_cur), 80.0);
  // Odometry off by 4 cm, 3 cm and 1.5 degrees.
  const SE2 guess = T_ref_cur_true * SE2(0.04, -0.03, 1.5 * kDeg);
  const ScanMatchResult r = MatchScans(ref, cur, guess);
  ASSERT_EQ(r.status, ScanMatchStatus::kConverged) << ScanMatchStatusName(r.status);
  EXPECT_NEAR(r.T_ref_cur.x(), T_ref_cur_true.x(), 1e-3);
  EXPECT_NEAR(r.T_ref_cur.y(), T_ref_cur_true.y(), 1e-3);
  EXPECT_NEAR(r.T_ref_cur.angle(), T_ref_cur_true.angle(), 0.01 * kDeg);
  EXPECT_LT(r.mean_residual_m, 1e-3);
  EXPECT_GT(r.correspondences, 200);
}

TEST(MatchScans, CorridorAxisStaysAtOdometryPrior) {
  // Two parallel walls 3 m apart, far longer than the gated range: nothing constrains x.
  const std::vector<Segment> walls = {{{-500, -1.5}, {500, -1.5}}, {{-500, 1.5}, {500, 1.5}}};
  const SE2 T_w_ref(0.0, 0.2, 0.0);
  const SE2 T_ref_cur_true(0.5, 0.05, 2.0 * kDeg);
  const ScanReference ref = Reference(RayCast(walls, T_w_ref));
  const auto cur = ScanToPoints(RayCast(walls, T_w_ref * T_ref_cur_true), 80.0);
  const SE2 guess = T_ref_cur_true * SE2(-0.2, 0.03, 1.0 * kDeg);
  const ScanMatchResult r = MatchScans(ref, cur, guess);
  if (r.accepted()) {
    // Along the corridor: no jump away from the odometry guess.
    EXPECT_NEAR(r.T_ref_cur.x(), guess.x(), 0.02);
    // Across it and in heading: the walls constrain the estimate.
    EXPECT_NEAR(r.T_ref_cur.y(), T_ref_cur_true.y(), 2e-3);
    EXPECT_NEAR(r.T_ref_cur.angle(), T_ref_cur_true.angle(), 0.05 * kDeg);
  } else {
    EXPECT_NEAR(r.T_ref_cur.x(), guess.x(), 1e-12);
  }
}

TEST(MatchScans, TooFewCorrespondencesFallsBackToGuess) {
  const ScanReference ref({{1.0, 0.0}, {1.0, 0.1}, {1.0, 0.2}}, 0.3, 0.5);
  const SE2 guess(0.1, 0.0, 0.0);
  const ScanMatchResult r = MatchScans(ref, {{0.9, 0.1}}, guess);
  EXPECT_EQ(r.status, ScanMatchStatus::kTooFewCorrespondences);
  EXPECT_NEAR(r.T_ref_cur.x(), 0.1, 1e-12);
}

TEST(ScanOdometry, CorrectsDriftingOdometryInRoom) {
  // 40 scans along an arc in the room; the odometry under-reads each turn by 20 % and
  // each step by 5 %, the scans are exact.
  const auto walls = Room();
  CarmenLog log;
  SE2 truth(-2.0, -1.5, 0.3), odom = truth;
  const SE2 step(0.08, 0.0, 2.0 * kDeg), odom_step(0.076, 0.0, 1.6 * kDeg);
  for (int k = 0; k < 40; ++k) {
    CarmenLaserScan scan = RayCast(walls, truth);
    scan.odom_pose = {odom.x(), odom.y(), odom.angle()};
    scan.laser_pose = scan.odom_pose;
    scan.ipc_timestamp_s = 0.1 * k;
    log.scans.push_back(scan);
    truth = truth * step;
    odom = odom * odom_step;
  }
  const ScanOdometryResult r = RunScanOdometry(log);
  ASSERT_EQ(r.trajectory.size(), 40u);
  EXPECT_EQ(r.rejected, 0);
  const SE2 truth_last = SE2(-2.0, -1.5, 0.3) * [&] {
    SE2 t;
    for (int k = 0; k < 39; ++k) t = t * step;
    return t;
  }();
  const Eigen::Vector3d& p = r.trajectory.back().position;
  EXPECT_NEAR(p.x(), truth_last.x(), 5e-3);
  EXPECT_NEAR(p.y(), truth_last.y(), 5e-3);
  const Eigen::Matrix3d R = r.trajectory.back().orientation.toRotationMatrix();
  EXPECT_NEAR(std::atan2(R(1, 0), R(0, 0)), truth_last.angle(), 0.05 * kDeg);
  // The odometry alone ends off by more than 10 cm.
  const auto& o = log.scans.back().odom_pose;
  EXPECT_GT(std::hypot(o.x_m - truth_last.x(), o.y_m - truth_last.y()), 0.1);
}

TEST(ScanOdometry, BeatsRawOdometryOnMitCsail) {
  STRNAV_REQUIRE_DATA(clf, "slam2d/mit-csail.clf.bz2");
  STRNAV_REQUIRE_DATA(rel, "slam2d/mit-csail.relations");
  const CarmenLog log = ReadCarmenLog(clf);
  const auto relations = ReadRelations(rel);
  const RelationsResult odom = EvaluateRelations(relations, ScanOdometryTrajectory(log));
  const ScanOdometryResult s = RunScanOdometry(log);
  ASSERT_EQ(s.trajectory.size(), log.scans.size());
  const RelationsResult scan = EvaluateRelations(relations, s.trajectory);
  EXPECT_NEAR(odom.translation_m.mean, 1.68, 0.01);
  EXPECT_LT(scan.translation_m.mean, odom.translation_m.mean);
  EXPECT_GT(s.matched, static_cast<int>(log.scans.size()) / 2);
}

TEST(ScanOdometry, BeatsRawOdometryOnIntel) {
  STRNAV_REQUIRE_DATA(clf, "slam2d/intel.clf.bz2");
  STRNAV_REQUIRE_DATA(rel, "slam2d/intel.relations");
  const CarmenLog log = ReadCarmenLog(clf);
  const auto relations = ReadRelations(rel);
  const RelationsResult odom = EvaluateRelations(relations, ScanOdometryTrajectory(log));
  const RelationsResult scan = EvaluateRelations(relations, RunScanOdometry(log).trajectory);
  // Measured: odometry 7.37 m / 39.2 deg, scan_to_scan 0.72 m / 3.0 deg.
  EXPECT_LT(scan.translation_m.mean, 0.5 * odom.translation_m.mean);
  EXPECT_LT(scan.rotation_deg.mean, 0.5 * odom.rotation_deg.mean);
}

}  // namespace
}  // namespace strnav::estimation
