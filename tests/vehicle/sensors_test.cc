#include "strnav/vehicle/sensors.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "strnav/vehicle/scenario.h"
#include "strnav/vehicle/simulator.h"

namespace strnav::vehicle {
namespace {

constexpr double kDeg = M_PI / 180.0;

std::string Source(const std::string& relative) {
  return std::string(STRNAV_SOURCE_DIR) + "/" + relative;
}

struct Recorder : SimulatorListener {
  std::vector<msg::LaserScan> scans;
  std::vector<msg::PointCloud> clouds;
  std::vector<msg::Imu> imu;
  void OnScan(const msg::LaserScan& m) override { scans.push_back(m); }
  void OnCloud(const msg::PointCloud& m, double) override { clouds.push_back(m); }
  void OnImu(const msg::Imu& m) override { imu.push_back(m); }
};

/// Range from (ox, oy, oz) along d to the inside of the box room (walls x = 0, 10,
/// y = 0, 6, 2 m high) or the ground; +inf if the ray leaves over the walls.
double RoomRange(const Eigen::Vector3d& o, const Eigen::Vector3d& d) {
  double wall = kNoHit;
  if (d.x() > 0) wall = std::min(wall, (10 - o.x()) / d.x());
  if (d.x() < 0) wall = std::min(wall, -o.x() / d.x());
  if (d.y() > 0) wall = std::min(wall, (6 - o.y()) / d.y());
  if (d.y() < 0) wall = std::min(wall, -o.y() / d.y());
  const double z = o.z() + wall * d.z();
  if (z < 0 || z > 2) wall = kNoHit;
  const double ground = d.z() < 0 ? -o.z() / d.z() : kNoHit;
  return std::min(wall, ground);
}

/// The box room standing still for 0.1 s (one sweep), with one of its LiDARs.
Recorder RunBoxRoom(bool lidar_3d, Scenario* sc) {
  *sc = LoadScenario(Source("data/scenarios/box_room.yaml"));
  (lidar_3d ? sc->sim.sensors.lidar_2d : sc->sim.sensors.lidar_3d).enabled = false;
  Recorder rec;
  Simulator sim(sc->sim, sc->scene, sc->seed);
  sim.set_listener(&rec);
  sim.Reset(sc->start);
  for (int n = 0; n < 20; ++n) sim.Step(0.0, 0.0);
  return rec;
}

TEST(Lidar, TwoDimensionalScanInABoxRoomIsAnalytic) {
  Scenario sc;
  const Recorder rec = RunBoxRoom(false, &sc);
  ASSERT_EQ(rec.scans.size(), 1u);
  const msg::LaserScan& s = rec.scans[0];
  ASSERT_EQ(s.ranges_m.size(), 360u);
  EXPECT_NEAR(s.angle_min_rad, -M_PI, 1e-12);
  EXPECT_NEAR(s.time_increment_s, 0.1 / 360, 1e-12);
  // Mount (0.5, 0.1, 0.4), yaw 10 deg, on the base at (4, 2.5, 0.3 rad).
  const double yaw = 0.3, c = std::cos(yaw), sn = std::sin(yaw);
  const Eigen::Vector3d o(4 + c * 0.5 - sn * 0.1, 2.5 + sn * 0.5 + c * 0.1, 0.4);
  for (size_t k = 0; k < s.ranges_m.size(); ++k) {
    const double a = yaw + 10 * kDeg + s.angle_min_rad + k * s.angle_increment_rad;
    const double expected = RoomRange(o, {std::cos(a), std::sin(a), 0.0});
    ASSERT_NEAR(s.ranges_m[k], expected, 2e-6 * expected) << "beam " << k;
  }
}

TEST(Lidar, ThreeDimensionalCloudHitsGroundAndWallsAtAnalyticRanges) {
  Scenario sc;
  const Recorder rec = RunBoxRoom(true, &sc);
  ASSERT_EQ(rec.clouds.size(), 1u);
  const LidarParams& p = sc.sim.sensors.lidar_3d;
  const double yaw = 0.3, c = std::cos(yaw), sn = std::sin(yaw);
  const Eigen::Vector3d o(4 + c * 0.2, 2.5 + sn * 0.2, 0.8);
  // Every (column, ring) with an analytic hit must be in the cloud at that range.
  int expected_points = 0, ground_points = 0;
  std::vector<double> expected(static_cast<size_t>(p.columns()) * 16, kNoHit);
  for (int col = 0; col < p.columns(); ++col) {
    for (int ring = 0; ring < 16; ++ring) {
      const double az = yaw - M_PI + col * p.resolution_rad, el = (-15 + 2 * ring) * kDeg;
      const Eigen::Vector3d d(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az),
                              std::sin(el));
      const double r = RoomRange(o, d);
      expected[static_cast<size_t>(col) * 16 + ring] = r;
      expected_points += r <= p.max_range_m;
      ground_points += d.z() < 0 && std::abs(r + o.z() / d.z()) < 1e-9;
    }
  }
  const msg::PointCloud& cloud = rec.clouds[0];
  ASSERT_EQ(static_cast<int>(cloud.points.size()), expected_points);
  EXPECT_GT(ground_points, 500);  // the ground is really tested
  for (const msg::CloudPoint& q : cloud.points) {
    const int col = static_cast<int>(std::lround(q.time_s / p.time_increment_s()));
    const double r =
        std::sqrt(double(q.x_m) * q.x_m + double(q.y_m) * q.y_m + double(q.z_m) * q.z_m);
    ASSERT_NEAR(r, expected[static_cast<size_t>(col) * 16 + q.ring], 5e-6 * r)
        << "column " << col << " ring " << q.ring;
    // Ring elevations as documented: ring 0 the lowest, 2 deg apart.
    EXPECT_NEAR(std::asin(q.z_m / r), (-15 + 2 * q.ring) * kDeg, 1e-5);
  }
}

TEST(Lidar, MovingSensorSeesTheWallFromThePoseAtEachPointsTime) {
  Scene scene(Scene::Options{false, 0.2, 1.0});  // no ground: only the wall
  Box wall;
  wall.center_m = {20.1, 0, 0};
  wall.size_m = {0.2, 40, 20};  // its face at x = 20
  scene.AddBox(wall);
  SimulatorConfig cfg;
  LidarParams& l = cfg.sensors.lidar_3d;
  l.enabled = true;
  l.rings = 16;
  l.min_elevation_rad = -15 * kDeg;
  l.max_elevation_rad = 15 * kDeg;
  l.resolution_rad = 1 * kDeg;
  l.range_sigma_m = 0.0;
  l.max_range_m = 60;
  l.mount.x_m = 0.2;
  l.mount.z_m = 0.8;
  Recorder rec;
  Simulator sim(cfg, scene, 1);
  sim.set_listener(&rec);
  sim.Reset({});
  for (int n = 0; n < 60; ++n) sim.Step(2.0, 0.0);  // ideal plant: 2 m/s from the first step
  ASSERT_GE(rec.clouds.size(), 2u);
  const msg::PointCloud& cloud = rec.clouds[1];  // the sweep of [0.1, 0.2) s
  EXPECT_NEAR(cloud.header.stamp_s, 0.1, 1e-12);
  int checked = 0;
  double t_min = 1, t_max = 0;
  for (const msg::CloudPoint& q : cloud.points) {
    if (q.x_m <= 0 || std::abs(q.y_m) > q.x_m) continue;
    const double t = cloud.header.stamp_s + q.time_s;
    const double sensor_x = 2.0 * t + 0.2;
    ASSERT_NEAR(q.x_m, 20.0 - sensor_x, 1e-4) << "point at " << t;
    t_min = std::min(t_min, double(q.time_s));
    t_max = std::max(t_max, double(q.time_s));
    ++checked;
  }
  EXPECT_GT(checked, 1000);
  // The points span a quarter turn, 0.025 s = 5 cm of travel (500 x the tolerance): a
  // sweep cast from one pose would fail.
  EXPECT_GT(t_max - t_min, 0.024);
}

TEST(Imu, AtRestReadsGravityAndZeroRateWithTheStatedNoise) {
  ImuParams p;
  p.enabled = true;
  p.gyro_random_walk = 0.0;
  p.accel_random_walk = 0.0;
  ImuModel imu(p, SensorSeed(5, SensorId::kImu));
  PlantState rest;
  const int n = 40000;
  Eigen::Vector3d sg = Eigen::Vector3d::Zero(), sa = sg, sg2 = sg, sa2 = sg;
  for (int k = 0; k < n; ++k) {
    const msg::Imu m = imu.Measure(k / p.rate_hz, rest, 0.0);
    sg += m.angular_velocity_radps;
    sa += m.linear_acceleration_mps2;
    sg2 += m.angular_velocity_radps.cwiseProduct(m.angular_velocity_radps);
    sa2 += m.linear_acceleration_mps2.cwiseProduct(m.linear_acceleration_mps2);
  }
  const Eigen::Vector3d mg = sg / n, ma = sa / n;
  const Eigen::Vector3d vg = sg2 / n - mg.cwiseProduct(mg), va = sa2 / n - ma.cwiseProduct(ma);
  const double sigma_g = p.gyro_noise_density * std::sqrt(p.rate_hz);
  const double sigma_a = p.accel_noise_density * std::sqrt(p.rate_hz);
  const Eigen::Vector3d gravity(0, 0, 9.80665);
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(mg[i], 0.0, 5 * sigma_g / std::sqrt(n));
    EXPECT_NEAR(ma[i], gravity[i], 5 * sigma_a / std::sqrt(n));
    EXPECT_NEAR(std::sqrt(vg[i]), sigma_g, 0.03 * sigma_g);
    EXPECT_NEAR(std::sqrt(va[i]), sigma_a, 0.03 * sigma_a);
  }
}

TEST(Imu, MountRotationAndBiasWalk) {
  ImuParams p;
  p.enabled = true;
  p.mount.roll_rad = M_PI / 2;  // y axis of the IMU points up
  p.gyro_noise_density = p.accel_noise_density = 0.0;
  p.gyro_random_walk = 0.0;
  p.accel_random_walk = 0.0;
  ImuModel imu(p, 1);
  const msg::Imu m = imu.Measure(0.0, PlantState{}, 0.0);
  EXPECT_NEAR(m.linear_acceleration_mps2.y(), 9.80665, 1e-12);
  EXPECT_NEAR(m.linear_acceleration_mps2.z(), 0.0, 1e-12);
  // A bias random walk of 0.01 m/s^3/sqrt(Hz) over 100 s has sigma 0.1 m/s^2 per axis:
  // over 3 axes x 20 seeds the mean square must be near 0.01.
  p.mount = Mount{};
  p.accel_random_walk = 0.01;
  double sum_sq = 0.0;
  for (int seed = 0; seed < 20; ++seed) {
    ImuModel walk(p, seed);
    for (int k = 0; k < 20000; ++k) walk.Measure(k / p.rate_hz, PlantState{}, 0.0);
    sum_sq += walk.accel_bias().squaredNorm();
  }
  EXPECT_NEAR(sum_sq / 60, 0.01, 0.005);  // chi-square with 60 dof: +-0.0037 at 2 sigma
}

TEST(Imu, OnACircleSeesCentripetalAccelerationAtTheLeverArm) {
  SimulatorConfig cfg;
  ImuParams& p = cfg.sensors.imu;
  p.enabled = true;
  p.mount.x_m = 0.2;
  p.mount.y_m = 0.1;
  p.mount.z_m = 0.3;
  p.gyro_noise_density = p.accel_noise_density = p.gyro_random_walk = p.accel_random_walk = 0.0;
  Recorder rec;
  Simulator sim(cfg, Scene(), 1);
  sim.set_listener(&rec);
  sim.Reset({});
  for (int n = 0; n < 400; ++n) sim.Step(1.0, 0.3);
  const double r = 1.0 * std::tan(0.3) / cfg.nominal.wheelbase_m;
  const msg::Imu& m = rec.imu.back();
  // a_p = a_rear + omega x (omega x p), a_rear = (0, v r, 0).
  EXPECT_NEAR(m.angular_velocity_radps.z(), r, 1e-9);
  EXPECT_NEAR(m.linear_acceleration_mps2.x(), -r * r * 0.2, 1e-5);
  EXPECT_NEAR(m.linear_acceleration_mps2.y(), 1.0 * r - r * r * 0.1, 1e-5);
  EXPECT_NEAR(m.linear_acceleration_mps2.z(), 9.80665, 1e-12);
}

TEST(Encoders, WheelOdometryFollowsTheTruthWithoutNoise) {
  SimulatorConfig cfg;
  cfg.sensors.encoders.enabled = true;
  cfg.sensors.encoders.speed_sigma_mps = 0.0;
  cfg.sensors.encoders.steer_sigma_rad = 0.0;
  struct : SimulatorListener {
    msg::Odometry last;
    int n = 0;
    void OnEncoders(const EncoderMsg&, const msg::Odometry& o) override {
      last = o;
      ++n;
    }
  } rec;
  Simulator sim(cfg, Scene(), 1);
  sim.set_listener(&rec);
  sim.Reset({3.0, 4.0, 1.0});  // the odom frame is this pose
  for (int n = 0; n < 401; ++n) sim.Step(1.0, 0.2);
  EXPECT_EQ(rec.n, 101);  // 50 Hz over [0, 2.005) s
  // At t = 2 s the truth in the odom frame is the exact arc from the origin.
  const Pose2 arc = KinematicStep(cfg.nominal, {}, 1.0, 0.2, 2.0);
  EXPECT_NEAR(rec.last.header.stamp_s, 2.0, 1e-12);
  EXPECT_EQ(rec.last.header.frame_id, "odom");
  EXPECT_EQ(rec.last.child_frame_id, "base_link");
  const Eigen::Isometry3d& T = rec.last.T_frame_child;
  EXPECT_NEAR(T.translation().x(), arc.x_m, 0.02);  // the first 20 ms at rest
  EXPECT_NEAR(T.translation().y(), arc.y_m, 0.02);
  EXPECT_NEAR(msg::Yaw(T), arc.yaw_rad, 0.01);
}

TEST(Gps, FixesAreTheAntennaPositionOnTheLocalTangentPlane) {
  GpsParams p;
  p.enabled = true;
  p.position_sigma_m = p.altitude_sigma_m = 0.0;
  p.mount.x_m = 0.5;
  p.mount.z_m = 1.0;
  GpsModel gps(p, 1);
  PlantState s;
  s.pose = {0.0, 99.5, M_PI / 2};  // facing north: the antenna is at (0, 100)
  const msg::GpsFix m = gps.Measure(0.0, s);
  EXPECT_EQ(m.header.frame_id, "gps");
  EXPECT_EQ(m.status, 0);
  EXPECT_EQ(m.position_covariance_type, 2);
  EXPECT_EQ(m.position_covariance_m2, Eigen::Matrix3d::Zero());
  EXPECT_NEAR(m.latitude_deg, p.origin_latitude_deg + 100.0 / 6378137.0 * 180 / M_PI, 1e-12);
  EXPECT_NEAR(m.longitude_deg, p.origin_longitude_deg, 1e-12);
  EXPECT_NEAR(m.altitude_m, p.origin_altitude_m + 1.0, 1e-12);
  // With noise: the horizontal error has the stated sigma.
  p.position_sigma_m = 0.5;
  GpsModel noisy(p, 2);
  double sum_sq = 0.0;
  const int n = 20000;
  const double metres_per_deg_lon =
      6378137.0 * std::cos(p.origin_latitude_deg * M_PI / 180) * M_PI / 180;
  for (int k = 0; k < n; ++k) {
    const msg::GpsFix f = noisy.Measure(0.0, s);  // truth: x = 0, on the origin's meridian
    const double ex = (f.longitude_deg - p.origin_longitude_deg) * metres_per_deg_lon;
    sum_sq += ex * ex;
  }
  EXPECT_NEAR(std::sqrt(sum_sq / n), 0.5, 0.02);
  const msg::GpsFix f = noisy.Measure(0.0, s);
  EXPECT_DOUBLE_EQ(f.position_covariance_m2(0, 0), 0.25);
  EXPECT_DOUBLE_EQ(f.position_covariance_m2(1, 1), 0.25);
}

TEST(Sensors, SeedsDifferPerSensorAndScenario) {
  EXPECT_NE(SensorSeed(1, SensorId::kImu), SensorSeed(1, SensorId::kLidar3d));
  EXPECT_NE(SensorSeed(1, SensorId::kImu), SensorSeed(2, SensorId::kImu));
  EXPECT_EQ(SensorSeed(1, SensorId::kImu), SensorSeed(1, SensorId::kImu));
}

}  // namespace
}  // namespace strnav::vehicle
