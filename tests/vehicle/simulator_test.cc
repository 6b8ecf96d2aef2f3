#include "strnav/vehicle/simulator.h"

#include <cmath>
#include <cstring>

#include <gtest/gtest.h>

#include "strnav/vehicle/scenario.h"

namespace strnav::vehicle {
namespace {

std::string Source(const std::string& relative) {
  return std::string(STRNAV_SOURCE_DIR) + "/" + relative;
}

/// Every field of every message, in order, as numbers.
struct Flatten : SimulatorListener {
  std::vector<double> all, imu, cloud;
  std::vector<double> stamps_per_kind[6];
  void Put(std::vector<double>* v, std::initializer_list<double> x) {
    v->insert(v->end(), x);
    all.insert(all.end(), x);
  }
  void OnGroundTruth(const GroundTruthMsg& m) override {
    Put(&stamps_per_kind[0], {m.t_s, m.state.pose.x_m, m.state.pose.y_m, m.state.pose.yaw_rad});
  }
  void OnEncoders(const EncoderMsg& m, const msg::Odometry& o) override {
    Put(&stamps_per_kind[1], {m.t_s, m.speed_mps, m.steer_rad, o.T_frame_child.translation().x(),
                              o.T_frame_child.translation().y()});
  }
  void OnImu(const msg::Imu& m) override {
    const Eigen::Vector3d& w = m.angular_velocity_radps;
    const Eigen::Vector3d& a = m.linear_acceleration_mps2;
    stamps_per_kind[2].push_back(m.header.stamp_s);
    Put(&imu, {m.header.stamp_s, w.x(), w.y(), w.z(), a.x(), a.y(), a.z()});
  }
  void OnGps(const msg::GpsFix& m) override {
    Put(&stamps_per_kind[3], {m.header.stamp_s, m.latitude_deg, m.longitude_deg, m.altitude_m});
  }
  void OnScan(const msg::LaserScan& m) override {
    stamps_per_kind[4].push_back(m.header.stamp_s);
    for (float r : m.ranges_m) all.push_back(r);
  }
  void OnCloud(const msg::PointCloud& m, double) override {
    stamps_per_kind[5].push_back(m.header.stamp_s);
    for (const msg::CloudPoint& p : m.points) {
      Put(&cloud, {p.x_m, p.y_m, p.z_m, p.intensity, double(p.ring), p.time_s});
    }
  }
};

Flatten RunDemo(std::uint64_t seed, double duration_s) {
  const Scenario sc = LoadScenario(Source("data/scenarios/demo_drive.yaml"));  // map not added
  Simulator sim(sc.sim, sc.scene, seed);
  Flatten f;
  sim.set_listener(&f);
  sim.Reset(sc.start);
  while (sim.time_s() < duration_s - 1e-9) {
    const DriveSegment c = sc.CommandAt(sim.time_s());
    sim.Step(c.v_mps, c.steer_rad);
  }
  return f;
}

TEST(Simulator, SameSeedSameMessagesOtherSeedOtherNoise) {
  const Flatten a = RunDemo(7, 0.5), b = RunDemo(7, 0.5), c = RunDemo(8, 0.5);
  ASSERT_GT(a.all.size(), 10000u);
  ASSERT_EQ(a.all.size(), b.all.size());
  EXPECT_EQ(std::memcmp(a.all.data(), b.all.data(), a.all.size() * sizeof(double)), 0);
  // Another seed: the same number of IMU samples, each one different.
  ASSERT_EQ(a.imu.size(), c.imu.size());
  int differ = 0;
  for (size_t k = 0; k < a.imu.size(); ++k) differ += a.imu[k] != c.imu[k];
  EXPECT_GT(differ, static_cast<int>(a.imu.size() * 6 / 7) - 10);  // all but the stamps
  EXPECT_NE(a.cloud, c.cloud);
}

TEST(Simulator, SensorsFireAtTheirRatesOnExactStamps) {
  const Flatten f = RunDemo(7, 1.0);
  // [0, 1) s: ground truth 100 Hz, IMU 200 Hz, GPS 5 Hz, 10 Hz LiDARs (the sweep
  // starting at 0.9 s completes before 1 s).
  EXPECT_EQ(f.stamps_per_kind[0].size(), 100u * 4);
  EXPECT_EQ(f.stamps_per_kind[1].size(), 50u * 5);
  EXPECT_EQ(f.stamps_per_kind[2].size(), 200u);
  EXPECT_EQ(f.stamps_per_kind[3].size(), 5u * 4);
  EXPECT_EQ(f.stamps_per_kind[4].size(), 10u);
  EXPECT_EQ(f.stamps_per_kind[5].size(), 10u);
  for (size_t k = 0; k < f.stamps_per_kind[2].size(); ++k) {
    EXPECT_EQ(f.stamps_per_kind[2][k], k / 200.0);
  }
}

TEST(Simulator, NonDividingRatesAreStampedExactlyAndInterpolated) {
  SimulatorConfig cfg;
  cfg.sensors.ground_truth_rate_hz = 30.0;  // does not divide 200 Hz
  struct : SimulatorListener {
    std::vector<GroundTruthMsg> gt;
    void OnGroundTruth(const GroundTruthMsg& m) override { gt.push_back(m); }
  } rec;
  Simulator sim(cfg, Scene(), 1);
  sim.set_listener(&rec);
  sim.Reset({});
  for (int n = 0; n < 200; ++n) sim.Step(1.0, 0.0);  // ideal: x = t from the first step
  ASSERT_EQ(rec.gt.size(), 30u);
  for (size_t k = 0; k < rec.gt.size(); ++k) {
    EXPECT_EQ(rec.gt[k].t_s, k / 30.0);
    EXPECT_NEAR(rec.gt[k].state.pose.x_m, k / 30.0, 1e-12);
  }
  EXPECT_THROW(
      [] {
        SimulatorConfig bad;
        bad.sensors.imu.enabled = true;
        bad.sensors.imu.rate_hz = 400;
        Simulator s(bad, Scene(), 1);
      }(),
      std::invalid_argument);
}

TEST(Simulator, FeedbackPoseFollowsTheProfile) {
  SimulatorConfig cfg;
  cfg.profile = RealisticProfile();  // noisy truth: 0.02 m, 0.5 deg
  Simulator sim(cfg, Scene(), 3);
  sim.Reset({1.0, 2.0, 0.5});
  const int n = 20000;
  double sx = 0, sxx = 0, syaw = 0, syy = 0;
  for (int k = 0; k < n; ++k) {
    const Pose2 p = sim.FeedbackPose();
    sx += p.x_m - 1.0;
    sxx += (p.x_m - 1.0) * (p.x_m - 1.0);
    syaw += p.yaw_rad - 0.5;
    syy += (p.yaw_rad - 0.5) * (p.yaw_rad - 0.5);
  }
  EXPECT_NEAR(sx / n, 0.0, 5 * 0.02 / std::sqrt(n));
  EXPECT_NEAR(std::sqrt(sxx / n), 0.02, 0.02 * 0.03);
  EXPECT_NEAR(syaw / n, 0.0, 5 * 0.0087 / std::sqrt(n));
  EXPECT_NEAR(std::sqrt(syy / n), 0.5 * M_PI / 180, 0.5 * M_PI / 180 * 0.03);
  SimulatorConfig ideal;
  Simulator exact(ideal, Scene(), 3);
  exact.Reset({1.0, 2.0, 0.5});
  EXPECT_EQ(exact.FeedbackPose().x_m, 1.0);
}

// A kidnapping: the vehicle is somewhere else, at rest; the clock goes on and the wheel
// odometry (integrated from the encoders) does not see the jump.
TEST(Simulator, RelocateMovesTheVehicleNotTheOdometry) {
  SimulatorConfig cfg;
  cfg.sensors.encoders.enabled = true;
  cfg.sensors.encoders.speed_sigma_mps = 0.0;
  cfg.sensors.encoders.steer_sigma_rad = 0.0;
  struct : SimulatorListener {
    msg::Odometry last;
    void OnEncoders(const EncoderMsg&, const msg::Odometry& o) override { last = o; }
  } rec;
  Simulator sim(cfg, Scene(), 1);
  sim.set_listener(&rec);
  sim.Reset({});
  for (int n = 0; n < 200; ++n) sim.Step(1.0, 0.0);  // 1 s at 1 m/s (ideal plant)
  const double odom_x = rec.last.T_frame_child.translation().x();
  sim.Relocate({5.0, 3.0, 1.0});
  EXPECT_DOUBLE_EQ(sim.state().pose.x_m, 5.0);
  EXPECT_DOUBLE_EQ(sim.state().pose.y_m, 3.0);
  EXPECT_DOUBLE_EQ(sim.state().v_mps, 0.0);
  EXPECT_DOUBLE_EQ(sim.time_s(), 1.0);
  sim.Step(0.0, 0.0);
  EXPECT_NEAR(sim.state().pose.x_m, 5.0, 1e-12);
  EXPECT_NEAR(rec.last.T_frame_child.translation().x(), odom_x, 0.03);  // one encoder period on
  EXPECT_NEAR(rec.last.T_frame_child.translation().y(), 0.0, 1e-9);
}

// The ideal plant takes a commanded speed or steering angle within one step, and its
// acceleration is the mean over the step (PlantState): a ramp reads its slope, a speed
// step dv reads dv / dt in one sample (the 300 m/s^2 at the start of demo_drive, from
// rest to 1.5 m/s at 200 Hz), a steering step the yaw-rate step's dr / dt times the
// lever arm. No artefact: the true acceleration of a plant without actuator dynamics.
TEST(Simulator, IdealImuReadsThePlantsStepMeanAccelerationSpeedStepsIncluded) {
  SimulatorConfig cfg;  // ideal profile, 200 Hz
  ImuParams& imu = cfg.sensors.imu;
  imu.enabled = true;
  imu.rate_hz = cfg.rate_hz;  // one sample per step, at its start
  imu.mount.x_m = 0.2;
  imu.gyro_noise_density = imu.gyro_random_walk = 0.0;
  imu.accel_noise_density = imu.accel_random_walk = 0.0;
  struct : SimulatorListener {
    std::vector<msg::Imu> m;
    void OnImu(const msg::Imu& x) override { m.push_back(x); }
  } rec;
  Simulator sim(cfg, Scene(), 1);
  sim.set_listener(&rec);
  sim.Reset({});
  const double dt = sim.dt_s(), a = 0.8, g = imu.gravity_mps2;
  for (int n = 0; n < 200; ++n) sim.Step(a * (n + 1) * dt, 0.0);  // 1 s ramp to 0.8 m/s
  for (int n = 0; n < 10; ++n) sim.Step(0.8, 0.0);
  sim.Step(1.3, 0.0);  // a 0.5 m/s step
  sim.Step(1.3, 0.0);
  const double delta = 0.2, r = 1.3 * std::tan(delta) / cfg.nominal.wheelbase_m;
  sim.Step(1.3, delta);  // a steering step: yaw rate 0 -> r
  ASSERT_EQ(rec.m.size(), 213u);
  for (int k = 0; k < 213; ++k) {
    const Eigen::Vector3d& f = rec.m[k].linear_acceleration_mps2;
    const double ax = k < 200 ? a : k == 210 ? 0.5 / dt : 0.0;
    if (k < 212) {
      EXPECT_NEAR(f.x(), ax, 1e-6) << "sample " << k;
      EXPECT_NEAR(f.y(), 0.0, 1e-9) << "sample " << k;
    }
    EXPECT_NEAR(f.z(), g, 1e-9) << "sample " << k;
  }
  // The steering step's sample: v r (turning) + (r / dt) 0.2 m (the yaw-rate step).
  const Eigen::Vector3d& f = rec.m[212].linear_acceleration_mps2;
  EXPECT_NEAR(f.y(), 1.3 * r + r / dt * 0.2, 1e-3 * r / dt);
  EXPECT_NEAR(f.x(), 0.0, 1e-2);
  EXPECT_GT(f.y(), 15.0);
}

}  // namespace
}  // namespace strnav::vehicle
