// The EKF: its motion model in closed form, the config loader's errors, and the peer
// test of robot_localization (test1.bag with test_ekf_localization_node_bag1.test).
#include <array>

#include "strnav/estimation/ekf.h"
#include "strnav/estimation/ekf_bag.h"

#include <gtest/gtest.h>

#include "../planning/data_dir.h"
#include "test_files.h"

namespace strnav::estimation {
namespace {

using strnav::testing::ErrorOf;
using strnav::testing::WriteBytes;

// A body speed of 2 m/s and a yaw rate of 0 measured at 10 Hz: after 1 s the robot,
// heading yaw0, is 2 m along (cos yaw0, sin yaw0).
TEST(Ekf, ConstantVelocityInTheBodyFrame) {
  EkfOptions o;
  o.two_d_mode = true;
  Ekf ekf(o);
  EkfMeasurement first;
  first.mask[kYaw] = true;
  first.z(kYaw) = 0.5;
  first.R(kYaw, kYaw) = 1e-9;
  ASSERT_TRUE(ekf.Process(first));
  for (int k = 1; k <= 10; ++k) {
    EkfMeasurement m;
    m.t_s = 0.1 * k;
    m.mask[kVx] = m.mask[kVyaw] = true;
    m.z(kVx) = 2.0;
    m.R(kVx, kVx) = m.R(kVyaw, kVyaw) = 1e-6;
    ASSERT_TRUE(ekf.Process(m));
  }
  // The first step starts at v = 0 (the speed is fused at the end of each step).
  EXPECT_NEAR(ekf.state()(kX), 1.8 * std::cos(0.5), 0.02);
  EXPECT_NEAR(ekf.state()(kY), 1.8 * std::sin(0.5), 0.02);
  EXPECT_NEAR(ekf.state()(kZ), 0.0, 1e-12);
  EXPECT_NEAR(ekf.state()(kYaw), 0.5, 1e-6);
}

TEST(Ekf, MahalanobisGateRejectsAnOutlier) {
  Ekf ekf(EkfOptions{});
  EkfMeasurement m;
  m.mask[kX] = true;
  m.R(kX, kX) = 0.01;
  m.mahalanobis_threshold = 3.0;
  ASSERT_TRUE(ekf.Process(m));
  m.t_s = 0.1;
  m.z(kX) = 0.05;
  EXPECT_TRUE(ekf.Process(m));
  m.t_s = 0.2;
  m.z(kX) = 50.0;
  EXPECT_FALSE(ekf.Process(m));
  EXPECT_LT(std::abs(ekf.state()(kX)), 0.1);
}

// Relative mode: the sensor's first pose is the origin. A sensor whose frame has the
// robot at (5, 2, yaw 1) first, then 1 m further along its heading, reads (0, 0, 0)
// and then (1, 0, 0).
Eigen::Isometry3d Pose2d(double x, double y, double yaw) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(x, y, 0.0);
  T.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return T;
}

TEST(EkfModes, RelativeSubtractsTheFirstPose) {
  EkfSensorConfig s;
  s.relative = true;
  for (int i : {kX, kY, kYaw}) s.mask[i] = true;
  PoseModeState st;
  EkfMeasurement m0, m1;
  m0.mask = m1.mask = s.mask;
  ApplyPoseModes(s, Pose2d(5, 2, 1), &st, &m0);
  EXPECT_NEAR(m0.z(kX), 0.0, 1e-12);
  EXPECT_NEAR(m0.z(kY), 0.0, 1e-12);
  EXPECT_NEAR(m0.z(kYaw), 0.0, 1e-12);
  ApplyPoseModes(s, Pose2d(5 + std::cos(1.0), 2 + std::sin(1.0), 1.2), &st, &m1);
  EXPECT_NEAR(m1.z(kX), 1.0, 1e-12);
  EXPECT_NEAR(m1.z(kY), 0.0, 1e-12);
  EXPECT_NEAR(m1.z(kYaw), 0.2, 1e-12);
}

// Differential mode: the pose's change over dt, fused as body velocities. 0.2 m along
// the heading and 0.05 rad in 0.1 s: vx = 2 m/s, vyaw = 0.5 rad/s; the pose entries
// are no longer fused, the velocity ones are, with variance 2 R / dt^2.
TEST(EkfModes, DifferentialFusesThePoseRateAsBodyVelocity) {
  EkfSensorConfig s;
  s.differential = true;
  for (int i : {kX, kY, kYaw}) s.mask[i] = true;
  PoseModeState st;
  EkfMeasurement m0, m1;
  m0.mask = m1.mask = s.mask;
  m1.t_s = 0.1;
  m1.R(kX, kX) = m1.R(kY, kY) = 0.01;
  m1.R(kYaw, kYaw) = 0.001;
  ApplyPoseModes(s, Pose2d(3, 4, 0.7), &st, &m0);
  for (int i = 0; i < kEkfStateSize; ++i) EXPECT_FALSE(m0.mask[i]) << i;  // nothing yet
  ApplyPoseModes(s, Pose2d(3 + 0.2 * std::cos(0.7), 4 + 0.2 * std::sin(0.7), 0.75), &st, &m1);
  for (int i : {kX, kY, kYaw}) EXPECT_FALSE(m1.mask[i]) << i;
  for (int i : {kVx, kVy, kVyaw}) EXPECT_TRUE(m1.mask[i]) << i;
  EXPECT_NEAR(m1.z(kVx), 2.0, 1e-9);
  EXPECT_NEAR(m1.z(kVy), 0.0, 1e-9);
  EXPECT_NEAR(m1.z(kVyaw), 0.5, 1e-9);
  EXPECT_NEAR(m1.R(kVx, kVx), 2 * 0.01 / 0.01, 1e-9);
  EXPECT_NEAR(m1.R(kVyaw, kVyaw), 2 * 0.001 / 0.01, 1e-9);
}

// Sensor timeout: one measurement at 0 s and the next at 1 s, a 30 Hz filter with a
// 0.1 s timeout predicts alone at the ticks in between once 0.1 s have passed.
TEST(EkfModes, TimeoutPredictsAloneBetweenMeasurements) {
  EkfConfig c;
  c.frequency_hz = 30.0;
  c.sensor_timeout_s = 0.1;
  c.options.two_d_mode = true;
  std::vector<EkfMeasurement> ms(2);
  for (auto& m : ms) {
    m.mask[kVx] = true;
    m.z(kVx) = 1.0;
    m.R(kVx, kVx) = 1e-6;
  }
  ms[1].t_s = 1.0;
  const EkfRunResult r = RunEkfOnMeasurements(ms, c);
  EXPECT_EQ(r.measurements, 2);
  // Ticks at k/30 s; a tick more than 0.1 s after the filter's last update predicts
  // alone (and is then the last update, as in robot_localization): k = 4, 8, ..., 28.
  EXPECT_EQ(r.timeout_predictions, 7);
  // The prediction carries the speed: at 1 s the robot is about 1 m along x.
  EXPECT_NEAR(r.final_state(kX), 1.0, 0.05);
}

// Out of order: an older measurement is fused without predicting backwards (as
// robot_localization does): the filter's clock stays at the newest time.
TEST(EkfModes, AnOlderMeasurementIsFusedWithoutGoingBack) {
  Ekf ekf(EkfOptions{});
  EkfMeasurement m;
  m.mask[kX] = true;
  m.R(kX, kX) = 0.01;
  m.t_s = 1.0;
  ASSERT_TRUE(ekf.Process(m));
  m.t_s = 2.0;
  m.z(kX) = 1.0;
  ASSERT_TRUE(ekf.Process(m));
  const double x_before = ekf.state()(kX);
  m.t_s = 1.5;  // late
  m.z(kX) = 2.0;
  ASSERT_TRUE(ekf.Process(m));
  EXPECT_EQ(ekf.time_s(), 2.0);
  EXPECT_GT(ekf.state()(kX), x_before);  // it still pulls the state
}

TEST(EkfConfig, ErrorsNameTheKey) {
  auto error = [](const std::string& name, const std::string& yaml) {
    const std::string p = WriteBytes(name, yaml);
    return ErrorOf([&] { LoadEkfConfig(p); });
  };
  const std::string mask =
      "[true, false, false, false, false, false, false, false, false, "
      "false, false, false, false, false, false]";
  EXPECT_NE(error("a.yaml", "odom0: /odom\nodom0_config: " + mask + "\nfrequencyy: 3\n")
                .find("a.yaml:3: frequencyy: unknown parameter"),
            std::string::npos);
  // Found by the ekf_yaml fuzzer: a key that is not a scalar escaped as yaml-cpp's bare
  // "bad conversion", naming no file.
  EXPECT_NE(error("k.yaml", "odom0: /odom\nodom0_config: " + mask + "\n? : x\n")
                .find("k.yaml:3: (not a scalar): unknown parameter"),
            std::string::npos);
  EXPECT_NE(error("b.yaml", "odom0: /odom\nodom0_config: [true]\n")
                .find("b.yaml:2: odom0_config: expected 15 booleans"),
            std::string::npos);
  EXPECT_NE(error("c.yaml", "odom0: /odom\n").find("odom0_config: missing"), std::string::npos);
  EXPECT_NE(error("d.yaml",
                  "odom0: /odom\nodom0_config: " + mask + "\nprocess_noise_covariance: [1, 2]\n")
                .find("process_noise_covariance: expected 225 numbers"),
            std::string::npos);
  EXPECT_NE(error("e.yaml", "frequency: abc\n").find("e.yaml:1: frequency: bad value 'abc'"),
            std::string::npos);
  EXPECT_NE(error("f.yaml", "frequency: 30\n").find("no sensor"), std::string::npos);
  EXPECT_NE(
      error("g.yaml", "frequency: 1e9\n").find("g.yaml:1: frequency: must be within (0, 1000] Hz"),
      std::string::npos);
  // NaN, infinity and absurd values in the noise, the mounts and the thresholds (they
  // ended in NaN poses, exit 0).
  const std::string odom = "odom0: /odom\nodom0_config: " + mask + "\n";
  std::string diagonal = "[";
  for (int i = 0; i < 15; ++i) diagonal += i == 7 ? ".nan, " : "0.01, ";
  diagonal.replace(diagonal.size() - 2, 2, "]");
  for (const auto& [file, line, part] : std::vector<std::array<std::string, 3>>{
           {"h.yaml", "process_noise_covariance: " + diagonal,
            "h.yaml:3: process_noise_covariance: entry (7, 7): nan is not a number"},
           {"i.yaml", "initial_estimate_covariance: " + std::string(diagonal).replace(1, 4, "-1"),
            "i.yaml:3: initial_estimate_covariance: entry (0, 0): -1 is not >= 0"},
           {"j.yaml", "odom0_mount: [0, 0, 1e300, 0, 0, 0]",
            "j.yaml:3: odom0_mount: z: 1e+300 is not <= 100 m"},
           {"k.yaml", "odom0_mount: [0, 0, 0, 0, .inf, 0]",
            "k.yaml:3: odom0_mount: pitch: .inf is not <= 6.283185307179586 rad"},
           {"l.yaml", "odom0_pose_rejection_threshold: -1",
            "l.yaml:3: odom0_pose_rejection_threshold: -1 is not >= 1e-06"},
           {"m.yaml", "sensor_timeout: .nan", "m.yaml:3: sensor_timeout: nan is not a number"},
           {"n.yaml", "gravitational_acceleration: 1e300",
            "n.yaml:3: gravitational_acceleration: 1e+300 is not <= 100 m/s^2"}}) {
    const std::string e = error(file, odom + line + "\n");
    EXPECT_NE(e.find(part), std::string::npos) << e;
  }
}

// Two measurements 1e9 s apart would mean 3e10 filter periods at 30 Hz: refused at once.
TEST(Ekf, AnAbsurdTimeSpanIsRefused) {
  EkfConfig c;
  EkfMeasurement a, b;
  a.mask[kVx] = b.mask[kVx] = true;
  a.R(kVx, kVx) = b.R(kVx, kVx) = 0.01;
  a.t_s = 1.0;
  b.t_s = 1e9;
  try {
    (void)RunEkfOnMeasurements({a, b}, c);
    FAIL() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("filter periods"), std::string::npos) << e.what();
  }
  b.t_s = 2.0;
  EXPECT_EQ(RunEkfOnMeasurements({a, b}, c).measurements, 2);
}

// robot_localization's own regression: final position (-40.0454, -76.9988, -2.6974),
// the peer's tolerance 1.0452 m; strnav's goal 0.25 m (its speed is measured by
// `strnav bench estimation`, not here).
TEST(Ekf, RobotLocalizationBag1PeerTest) {
  STRNAV_REQUIRE_DATA(bag, "odom_imu/robot_localization/test1.bag");
  const EkfConfig c = LoadEkfConfig(std::string(STRNAV_SOURCE_DIR) +
                                    "/data/configs/ekf_robot_localization_bag1.yaml");
  ASSERT_EQ(c.sensors.size(), 2u);
  const EkfRunResult r = RunEkfOnBag(bag, c);
  EXPECT_EQ(r.measurements, 3952 + 11865);
  EXPECT_NEAR(r.duration_s, 395.0, 1.0);
  const Eigen::Vector3d reference(-40.0454, -76.9988, -2.6974);
  const double distance = (r.final_state.head<3>() - reference).norm();
  EXPECT_LT(distance, 1.0452);  // the peer's tolerance
  EXPECT_LT(distance, 0.25);    // strnav's goal
  EXPECT_EQ(r.skipped, 0);
  ::testing::Test::RecordProperty("distance_to_reference_m", std::to_string(distance));
}

}  // namespace
}  // namespace strnav::estimation
