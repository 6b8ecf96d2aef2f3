#include "strnav/vehicle/scenario.h"

#include <cmath>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

namespace strnav::vehicle {
namespace {

std::string Source(const std::string& relative) {
  return std::string(STRNAV_SOURCE_DIR) + "/" + relative;
}

std::string ScenarioError(const std::string& text) {
  const auto p = std::filesystem::temp_directory_path() / "strnav_scenario_test.yaml";
  std::ofstream(p) << text;
  try {
    LoadScenario(p.string());
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "no error";
}

const char* kMinimal = "duration_s: 1\nstart: {x_m: 0, y_m: 0}\n";

TEST(Scenario, ShippedScenariosLoad) {
  const Scenario demo = LoadScenario(Source("data/scenarios/demo_drive.yaml"));
  EXPECT_EQ(demo.name, "demo_drive");
  EXPECT_DOUBLE_EQ(demo.duration_s, 60.0);
  EXPECT_EQ(demo.seed, 7u);
  ASSERT_TRUE(demo.map.has_value());
  EXPECT_TRUE(std::filesystem::exists(demo.map->path));
  EXPECT_EQ(demo.scene.num_agents(), 3);
  EXPECT_EQ(demo.scene.num_objects(), 5);
  const SensorSuite& s = demo.sim.sensors;
  EXPECT_TRUE(s.imu.enabled && s.encoders.enabled && s.lidar_2d.enabled && s.lidar_3d.enabled);
  EXPECT_DOUBLE_EQ(s.imu.rate_hz, 200.0);
  EXPECT_DOUBLE_EQ(s.encoders.rate_hz, 50.0);
  EXPECT_EQ(s.lidar_3d.rings, 16);
  EXPECT_NEAR(s.lidar_3d.min_elevation_rad, -15 * M_PI / 180, 1e-12);
  EXPECT_DOUBLE_EQ(s.lidar_2d.mount.x_m, 0.5);
  EXPECT_EQ(demo.drive.size(), 7u);
  const Scenario room = LoadScenario(Source("data/scenarios/box_room.yaml"));
  EXPECT_FALSE(room.map.has_value());
  EXPECT_FALSE(room.sim.sensors.imu.enabled);
}

TEST(Scenario, ScriptedDriveIsPiecewiseConstant) {
  Scenario s;
  s.drive = {{1.0, 0.5, 0.1}, {2.0, 1.0, -0.2}};
  EXPECT_EQ(s.CommandAt(0.5).v_mps, 0.0);  // before the first segment: stand still
  EXPECT_EQ(s.CommandAt(1.0).v_mps, 0.5);
  EXPECT_EQ(s.CommandAt(1.99).steer_rad, 0.1);
  EXPECT_EQ(s.CommandAt(7.0).steer_rad, -0.2);
}

TEST(Scenario, InlineAndNamedProfiles) {
  const auto p = std::filesystem::temp_directory_path() / "strnav_scenario_profile.yaml";
  std::ofstream(p) << kMinimal
                   << "profile:\n  name: mine\n  plant: {model: dynamic, delay_s: 0.05}\n";
  const Scenario s = LoadScenario(p.string());
  EXPECT_EQ(s.sim.profile.name, "mine");
  EXPECT_EQ(s.sim.profile.plant.model, PlantModel::kDynamic);
  EXPECT_DOUBLE_EQ(s.sim.profile.plant.delay_s, 0.05);
  std::ofstream(p) << kMinimal << "profile: realistic\n";
  EXPECT_EQ(LoadScenario(p.string()).sim.profile.name, "realistic");
}

TEST(Scenario, BadFilesNameTheKeyAndTheLine) {
  const std::string m = kMinimal;
  EXPECT_NE(ScenarioError(m + "sensors:\n  imu: {rate_hz: 100, rat: 3}\n")
                .find(":4: sensors.imu.rat: unknown key"),
            std::string::npos);
  EXPECT_NE(ScenarioError("start: {x_m: 0, y_m: 0}\n").find(":1: duration_s: is required"),
            std::string::npos);
  EXPECT_NE(ScenarioError("duration_s: 1\nstart: {x_m: 0}\n").find("start.y_m: is required"),
            std::string::npos);
  EXPECT_NE(ScenarioError(m + "sensors:\n  encoders:\n    rate_hz: -5\n")
                .find(":5: sensors.encoders.rate_hz: must be > 0"),
            std::string::npos);
  EXPECT_NE(ScenarioError("duration_s: .nan\nstart: {x_m: 0, y_m: 0}\n")
                .find(":1: duration_s: must be finite"),
            std::string::npos);
  EXPECT_NE(ScenarioError(m + "sensors:\n  lidar_3d: {rate_hz: 500}\n")
                .find("sensors.lidar_3d.rate_hz: 500 exceeds the simulation"),
            std::string::npos);
  // A LiDAR at 1e-6 deg would cast 3.6e8 rays a scan (it ran on without end).
  EXPECT_NE(ScenarioError(m + "sensors:\n  lidar_2d: {resolution_deg: 1e-6}\n")
                .find("sensors.lidar_2d.resolution_deg: 1e-06 is not >= 0.01"),
            std::string::npos);
  EXPECT_NE(ScenarioError(m + "drive:\n  - {t_s: 1}\n  - {t_s: 0.5}\n")
                .find(":5: drive[1].t_s: must be greater"),
            std::string::npos);
  EXPECT_NE(ScenarioError(m + "agents:\n  - {waypoints_m: [[1, 2]]}\n")
                .find(":4: agents[0].waypoints_m: needs a list of at least 2"),
            std::string::npos);
  EXPECT_NE(ScenarioError(m + "world:\n  boxes:\n    - {center_m: [1, 2], size_m: [1, 1, 1]}\n")
                .find("world.boxes[0].center_m: needs 3 numbers"),
            std::string::npos);
  // Found by the scenario_yaml fuzzer: a box 5.6e107 m away (its grid of the scene
  // overflowed an int); coordinates and sizes lie within 1e6 m, agents' speeds 100 m/s.
  EXPECT_NE(
      ScenarioError(m + "world:\n  boxes:\n    - {center_m: [1, 5.6e107, 0], size_m: [1, 1, 1]}\n")
          .find(":5: world.boxes[0].center_m: entry 1: 5.6e+107 is not <= 1e+06 m"),
      std::string::npos);
  EXPECT_NE(
      ScenarioError(m + "world:\n  polygons:\n    - {points_m: [[0, 0], [1, 0], [0, -2e6]]}\n")
          .find("world.polygons[0].points_m: -2e+06 is not >= -1e+06 m"),
      std::string::npos);
  EXPECT_NE(ScenarioError(m + "agents:\n  - {start_m: [0, 0], velocity_mps: [1e3, 0]}\n")
                .find("agents[0].velocity_mps: entry 0: 1000 is not <= 100 m/s"),
            std::string::npos);
  EXPECT_NE(ScenarioError(m + "map: {path: nowhere.yaml}\n").find("map.path"), std::string::npos);
  // A vehicle file that is not there: the scenario's line and key, then the path.
  const std::string no_vehicle = ScenarioError(m + "vehicle: ../configs/vehicle.yaml\n");
  EXPECT_NE(no_vehicle.find("strnav_scenario_test.yaml:3: vehicle: '"), std::string::npos)
      << no_vehicle;
  EXPECT_NE(no_vehicle.find("configs/vehicle.yaml': no such file"), std::string::npos)
      << no_vehicle;
  EXPECT_NE(ScenarioError(m + "profile: fast\n").find("not one of ideal|realistic"),
            std::string::npos);
  EXPECT_NE(
      ScenarioError(m + "agents:\n  - {shape: cylinder, size_m: [1, 1, 1], start_m: [0, 0]}\n")
          .find("agents[0].size_m: unknown key"),
      std::string::npos);
}

}  // namespace
}  // namespace strnav::vehicle
