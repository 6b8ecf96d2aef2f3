// The EKF: its motion model in closed form, the config loader's errors, and the peer
// test of robot_localization (test1.bag with test_ekf_localization_node_bag1.test).
#include "strnav/estimation/ekf.h"

#include <gtest/gtest.h>

#include <chrono>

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

TEST(EkfConfig, ErrorsNameTheKey) {
  auto error = [](const std::string& name, const std::string& yaml) {
    const std::string p = WriteBytes(name, yaml);
    return ErrorOf([&] { LoadEkfConfig(p); });
  };
  const std::string mask =
      "[true, false, false, false, false, false, false, false, false, "
      "false, false, false, false, false, false]";
  EXPECT_NE(error("a.yaml", "odom0: /odom\nodom0_config: " + mask + "\nfrequencyy: 3\n")
                .find("key 'frequencyy': unknown parameter"),
            std::string::npos);
  EXPECT_NE(error("b.yaml", "odom0: /odom\nodom0_config: [true]\n")
                .find("key 'odom0_config': expected 15 booleans"),
            std::string::npos);
  EXPECT_NE(error("c.yaml", "odom0: /odom\n").find("key 'odom0_config': missing"),
            std::string::npos);
  EXPECT_NE(error("d.yaml",
                  "odom0: /odom\nodom0_config: " + mask + "\nprocess_noise_covariance: [1, 2]\n")
                .find("key 'process_noise_covariance': expected 225 numbers"),
            std::string::npos);
  EXPECT_NE(error("e.yaml", "frequency: abc\n").find("key 'frequency': bad value 'abc'"),
            std::string::npos);
  EXPECT_NE(error("f.yaml", "frequency: 30\n").find("no sensor"), std::string::npos);
}

// robot_localization's own regression: final position (-40.0454, -76.9988, -2.6974),
// the peer's tolerance 1.0452 m; strnav's goal 0.25 m and >= 200x realtime (the
// speed is asserted loosely here, as the test machine is shared).
TEST(Ekf, RobotLocalizationBag1PeerTest) {
  STRNAV_REQUIRE_DATA(bag, "odom_imu/robot_localization/test1.bag");
  const EkfConfig c = LoadEkfConfig(std::string(STRNAV_SOURCE_DIR) +
                                    "/data/configs/ekf_robot_localization_bag1.yaml");
  ASSERT_EQ(c.sensors.size(), 2u);
  const auto start = std::chrono::steady_clock::now();
  const EkfRunResult r = RunEkfOnBag(bag, c);
  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_EQ(r.measurements, 3952 + 11865);
  EXPECT_NEAR(r.duration_s, 395.0, 1.0);
  const Eigen::Vector3d reference(-40.0454, -76.9988, -2.6974);
  const double distance = (r.final_state.head<3>() - reference).norm();
  EXPECT_LT(distance, 1.0452);  // the peer's tolerance
  EXPECT_LT(distance, 0.25);    // strnav's goal
  EXPECT_GT(r.duration_s / wall_s, 20.0);
  ::testing::Test::RecordProperty("distance_to_reference_m", std::to_string(distance));
}

}  // namespace
}  // namespace strnav::estimation
