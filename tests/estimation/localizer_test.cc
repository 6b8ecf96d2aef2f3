#include "strnav/estimation/localizer.h"

#include <cmath>
#include <vector>

#include <gtest/gtest.h>

namespace strnav::estimation {
namespace {

// The robot drives a circle (v = 1 m/s, w = 0.2 rad/s) from the origin; wheel odometry
// at 50 Hz with a yaw-rate bias, the IMU at 200 Hz exact; a scan every 0.1 s.
struct Drive {
  double v = 1.0, w = 0.2;
  opt::SE2 Truth(double t) const {
    return opt::SE2(v / w * std::sin(w * t), v / w * (1 - std::cos(w * t)), w * t);
  }
};

// Wheel odometry's twist (forward speed, yaw rate) and the gyro's yaw rate as messages.
msg::Odometry Odom(double t, double v, double w) {
  msg::Odometry o;
  o.header.stamp_s = t;
  o.linear_velocity_mps.x() = v;
  o.angular_velocity_radps.z() = w;
  return o;
}
msg::Imu Gyro(double t, double w) {
  msg::Imu m;
  m.header.stamp_s = t;
  m.angular_velocity_radps.z() = w;
  return m;
}

msg::LaserScan EmptyScan(double t) {
  msg::LaserScan s;
  s.header.stamp_s = t;
  s.range_min_m = 0.1;
  s.range_max_m = 30.0;
  return s;
}

// Runs 30 s with the given matcher; returns the final position error (m).
double FinalError(const MapMatcher& matcher) {
  const Drive d;
  DualLayerLocalizer loc(opt::SE2(), matcher);
  for (int k = 0; k <= 6000; ++k) {  // 200 Hz ticks
    const double t = k / 200.0;
    if (k % 4 == 0) loc.AddOdometry(Odom(t, d.v, d.w + 0.05));  // a biased odometry yaw rate
    loc.AddImu(Gyro(t, d.w));
    if (k % 20 == 0) loc.AddScan(EmptyScan(t), opt::SE2());
  }
  return (loc.T_map_base().translation() - d.Truth(30.0).translation()).norm();
}

TEST(Localizer, OdometryAndImuFusedInTheOdomFrame) {
  // Without a map layer the EKF weighs the gyro (sigma 0.01) against the biased
  // odometry yaw rate (0.05): the heading error stays small, the position drifts a bit.
  const double err = FinalError({});
  EXPECT_GT(err, 0.01);
  EXPECT_LT(err, 1.5);
}

TEST(Localizer, MapLayerCorrectsTheDrift) {
  const Drive d;
  double t_now = 0.0;
  int calls = 0;
  // An oracle matcher: the truth (the scan's frame is the base at the EKF's time).
  MapMatcher oracle = [&](const std::vector<Eigen::Vector2d>&, const opt::SE2&) {
    ++calls;
    MapMatch m;
    m.usable = true;
    m.T_map_scan = d.Truth(t_now);
    return m;
  };
  DualLayerLocalizer loc(opt::SE2(), oracle);
  for (int k = 0; k <= 6000; ++k) {
    const double t = k / 200.0;
    t_now = t;
    if (k % 4 == 0) loc.AddOdometry(Odom(t, d.v, d.w + 0.05));
    loc.AddImu(Gyro(t, d.w));
    if (k % 20 == 0) loc.AddScan(EmptyScan(t), opt::SE2());
  }
  EXPECT_EQ(loc.status(), LocalizationStatus::kTracking);
  EXPECT_NEAR(calls, 151, 1);  // every map_period_s = 0.2 s, not every scan
  EXPECT_EQ(loc.matches(), calls);
  // Between matches the drift is 0.2 s worth of it: millimetres.
  EXPECT_LT((loc.T_map_base().translation() - d.Truth(30.0).translation()).norm(), 0.01);
  EXPECT_LT(FinalError({}), 1.5);
}

TEST(Localizer, ReportsLossAndRecovers) {
  bool usable = true;
  MapMatcher matcher = [&](const std::vector<Eigen::Vector2d>&, const opt::SE2& prediction) {
    MapMatch m;
    m.usable = usable;
    m.T_map_scan = prediction;
    return m;
  };
  DualLayerLocalizer loc(opt::SE2(), matcher);
  for (int k = 0; k <= 100; ++k) {  // 10 s at 10 Hz; the matcher fails from 2 s to 7 s
    const double t = k / 10.0;
    usable = t < 2.0 || t >= 7.0;
    loc.AddOdometry(Odom(t, 0.5, 0.0));
    loc.AddScan(EmptyScan(t), opt::SE2());
    if (t >= 5.1 && t < 7.0) {
      EXPECT_EQ(loc.status(), LocalizationStatus::kLost) << t;
    }
    if (t < 5.0 || t >= 7.0) {
      EXPECT_EQ(loc.status(), LocalizationStatus::kTracking) << t;
    }
  }
  EXPECT_GT(loc.rejected(), 10);
}

// The map layer reports its own correction: a matcher that puts the robot 0.3 m
// ahead, 0.4 m left and 0.1 rad further round than predicted (from the second match
// on) makes a jump of exactly that, 0.5 m, once; the next matches agree with the
// corrected prediction (no jump); an unusable match corrects nothing.
TEST(Localizer, ReportsItsMapLayerCorrection) {
  const opt::SE2 offset(0.3, 0.4, 0.1);
  int calls = 0;
  bool usable = true;
  MapMatcher matcher = [&](const std::vector<Eigen::Vector2d>&, const opt::SE2& prediction) {
    MapMatch m;
    m.usable = usable;
    m.T_map_scan = ++calls == 2 ? prediction * offset : prediction;
    return m;
  };
  DualLayerLocalizer loc(opt::SE2(1.0, 2.0, 0.5), matcher);
  std::vector<MapMatch> results;
  for (int k = 0; k <= 8; ++k) {  // 0.8 s at 10 Hz: matches at 0, 0.2, 0.4, 0.6, 0.8 s
    const double t = k / 10.0;
    usable = k != 8;
    loc.AddOdometry(Odom(t, 0.5, 0.1));
    const opt::SE2 before = loc.T_map_base();
    if (auto r = loc.AddScan(EmptyScan(t), opt::SE2())) {
      results.push_back(*r);
      // The pose moved by the reported correction (and nothing else).
      const opt::SE2 expected = before * r->correction;
      EXPECT_NEAR((loc.T_map_base().translation() - expected.translation()).norm(), 0.0, 1e-9);
    }
  }
  ASSERT_EQ(results.size(), 5u);
  EXPECT_NEAR(results[0].correction_m(), 0.0, 1e-12);
  EXPECT_NEAR(results[1].correction_m(), 0.5, 1e-12);
  EXPECT_NEAR(results[1].correction_rad(), 0.1, 1e-12);
  EXPECT_NEAR(results[1].correction.x(), 0.3, 1e-12);
  EXPECT_NEAR(results[1].correction.y(), 0.4, 1e-12);
  EXPECT_NEAR(results[2].correction_m(), 0.0, 1e-12);
  EXPECT_NEAR(results[3].correction_m(), 0.0, 1e-12);
  EXPECT_FALSE(results[4].usable);
  EXPECT_EQ(results[4].correction_m(), 0.0);
}

TEST(Localizer, DeskewsTheScanWithTheTwist) {
  std::vector<Eigen::Vector2d> seen;
  MapMatcher capture = [&](const std::vector<Eigen::Vector2d>& points, const opt::SE2& p) {
    seen = points;
    MapMatch m;
    m.usable = true;
    m.T_map_scan = p;
    return m;
  };
  DualLayerLocalizer loc(opt::SE2(), capture);
  for (int k = 0; k <= 10; ++k) loc.AddOdometry(Odom(k * 0.01, 1.0, 0.0));  // at 1 m/s, t = 0.1 s
  msg::LaserScan scan = EmptyScan(0.0);  // beams at t = 0, 0.05 (and a dropped one)
  scan.angle_min_rad = 0.0;
  scan.angle_increment_rad = 0.0;
  scan.time_increment_s = 0.05;
  scan.ranges_m = {5.0f, 5.0f, std::numeric_limits<float>::infinity()};
  loc.AddScan(scan, opt::SE2(0.3, 0.0, 0.0));  // laser 0.3 m ahead of the base
  ASSERT_EQ(seen.size(), 2u);
  // The base was 0.1 m (0.05 m) behind its pose at 0.1 s when the beam was measured.
  EXPECT_NEAR(seen[0].x(), 5.3 - 0.1, 1e-3);
  EXPECT_NEAR(seen[1].x(), 5.3 - 0.05, 1e-3);
  EXPECT_NEAR(seen[0].y(), 0.0, 1e-9);
}

TEST(Localizer, GatesAnImuSpikeAndFrozenOdometry) {
  auto run = [](bool faults, int* gated) {
    const Drive d;
    DualLayerLocalizer loc(opt::SE2(), {});
    for (int k = 0; k <= 2000; ++k) {  // 10 s at 200 Hz
      const double t = k / 200.0;
      const bool frozen = faults && t >= 4.0 && t < 5.0;  // encoders stuck at zero
      if (k % 4 == 0) loc.AddOdometry(Odom(t, frozen ? 0.0 : d.v, frozen ? 0.0 : d.w));
      loc.AddImu(Gyro(t, faults && k == 600 ? 20.0 : d.w));  // one spike at 3 s
    }
    *gated = loc.gated();
    return loc.T_map_base();
  };
  int clean_gated = 0, faulty_gated = 0;
  const opt::SE2 clean = run(false, &clean_gated), faulty = run(true, &faulty_gated);
  EXPECT_EQ(clean_gated, 0);
  EXPECT_GE(faulty_gated, 1 + 40);  // the spike and the frozen second's odometry
  // The fused estimate barely notices: the heading within 0.02 rad, the position within
  // what coasting through one second on the IMU costs.
  EXPECT_LT(std::abs(std::remainder(faulty.angle() - clean.angle(), 2 * M_PI)), 0.02);
  EXPECT_LT((faulty.translation() - clean.translation()).norm(), 0.2);
}

// A scan of a 10 m x 8 m room (walls x = +-5, y = +-4) from a base pose, 360 beams.
msg::LaserScan RoomScan(double t, const opt::SE2& T_world_base) {
  msg::LaserScan s = EmptyScan(t);
  s.angle_min_rad = -M_PI;
  s.angle_increment_rad = 2 * M_PI / 360;
  for (int i = 0; i < 360; ++i) {
    const double a = T_world_base.angle() + s.angle_min_rad + i * s.angle_increment_rad;
    const Eigen::Vector2d d(std::cos(a), std::sin(a)), p = T_world_base.translation();
    double r = 1e9;
    for (double wall : {5.0, -5.0}) {
      if (std::abs(d.x()) > 1e-9 && (wall - p.x()) / d.x() > 0)
        r = std::min(r, (wall - p.x()) / d.x());
    }
    for (double wall : {4.0, -4.0}) {
      if (std::abs(d.y()) > 1e-9 && (wall - p.y()) / d.y() > 0)
        r = std::min(r, (wall - p.y()) / d.y());
    }
    s.ranges_m.push_back(static_cast<float>(r));
  }
  return s;
}

// Scan odometry alone (no wheel odometry, no map layer): scans of a room every 0.1 s
// while the robot speeds up along x at 0.5 m/s^2 for 3 s (2.25 m, 1.5 m/s), turning
// slowly; the EKF follows from the scan-to-scan increments. Returns the true pose.
opt::SE2 DriveThroughTheRoom(DualLayerLocalizer* loc) {
  opt::SE2 truth(-2.0, 0.5, 0.0);
  for (int k = 0; k <= 30; ++k) {
    const double t = 0.1 * k;
    truth = opt::SE2(-2.0 + 0.25 * t * t, 0.5, 0.05 * t);
    loc->AddImu(Gyro(t, 0.05));
    loc->AddScan(RoomScan(t, truth), opt::SE2());
  }
  return truth;
}

void ExpectFollowed(const DualLayerLocalizer& loc, const opt::SE2& truth, double x_tolerance_m) {
  EXPECT_NEAR(loc.T_map_base().x(), truth.x(), x_tolerance_m);
  EXPECT_NEAR(loc.T_map_base().y(), truth.y(), 0.1);
  EXPECT_NEAR(loc.ekf().state()(kVx), 1.5, 0.2);
}

TEST(Localizer, ScanOdometryTracksTheMotionWithoutWheels) {
  DualLayerLocalizer loc(opt::SE2(-2.0, 0.5, 0.0), {});
  const opt::SE2 truth = DriveThroughTheRoom(&loc);
  EXPECT_GE(loc.scan_odometry_updates(), 27);
  ExpectFollowed(loc, truth, 0.15);
}

// The same with every second scan matched (scan_odometry_every = 2): half the ICP
// runs, each over 0.2 s. With no wheels, under this acceleration, the EKF falls
// further behind between the updates: 0.19 m along x after 2.25 m (within 0.15 m with every
// scan); in the missions the wheels and the map layer hold the pose (same ATE).
TEST(Localizer, ScanOdometryOnEverySecondScanTracksTheMotion) {
  LocalizerOptions o;
  o.scan_odometry_every = 2;
  DualLayerLocalizer loc(opt::SE2(-2.0, 0.5, 0.0), {}, o);
  const opt::SE2 truth = DriveThroughTheRoom(&loc);
  EXPECT_GE(loc.scan_odometry_updates(), 13);
  EXPECT_LE(loc.scan_odometry_updates(), 15);  // scans 2, 4, ..., 30 against the one before
  ExpectFollowed(loc, truth, 0.25);
}

TEST(Localizer, InvalidOptionsNameTheField) {
  LocalizerOptions o;
  o.map_period_s = 0.0;
  try {
    DualLayerLocalizer loc(opt::SE2(), {}, o);
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("map_period_s"), std::string::npos);
  }
  o = {};
  o.beam_stride = 0;
  EXPECT_THROW(ValidateLocalizerOptions(o), std::invalid_argument);
  o = {};
  o.scan_odometry_every = 0;
  EXPECT_THROW(ValidateLocalizerOptions(o), std::invalid_argument);
  o = {};
  o.min_range_m = 30.0;
  EXPECT_THROW(ValidateLocalizerOptions(o), std::invalid_argument);
}

}  // namespace
}  // namespace strnav::estimation
