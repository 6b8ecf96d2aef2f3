#include "strnav/vehicle/scene_from_grid.h"

#include <cmath>

#include <gtest/gtest.h>

#include "strnav/planning/inflation.h"
#include "strnav/planning/map_io.h"
#include "strnav/vehicle/scenario.h"
#include "strnav/vehicle/vehicle_config.h"

namespace strnav::planning {
namespace {

TEST(SceneFromGrid, OccupiedAndUnknownCellsBecomeColumns) {
  OccupancyGrid g(20, 10, 0.5, 1.0, 2.0);
  g.set({10, 4}, Cell::kOccupied);  // x in [6, 6.5], y in [4, 4.5]
  g.set({14, 4}, Cell::kUnknown);   // x in [8, 8.5]
  vehicle::Scene scene;
  AddGridToScene(g, 1.5, &scene);
  const Eigen::Vector3d x(1, 0, 0);
  vehicle::RayHit h = scene.Cast({2.0, 4.25, 0.5}, x, 50, 0);
  EXPECT_EQ(h.kind, vehicle::HitKind::kColumn);
  EXPECT_NEAR(h.range_m, 4.0, 1e-12);
  EXPECT_EQ(h.index, 4 * 20 + 10);
  EXPECT_NEAR(scene.Cast({7.0, 4.25, 0.5}, x, 50, 0).range_m, 1.0, 1e-12);  // the unknown one
  EXPECT_EQ(scene.Cast({2.0, 4.25, 1.6}, x, 50, 0).kind, vehicle::HitKind::kNone);  // above
  vehicle::Scene known_only;
  AddGridToScene(g, 1.5, &known_only, /*unknown_occupied=*/false);
  EXPECT_EQ(known_only.Cast({7.0, 4.25, 0.5}, x, 50, 0).kind, vehicle::HitKind::kNone);
}

// The shipped demo drive keeps the vehicle's disc (radius D_s = half_width_m about
// its centre, L/2 ahead of the rear axle) in free space and away from the agents.
TEST(SceneFromGrid, DemoDriveStaysInFreeSpace) {
  const std::string src = STRNAV_SOURCE_DIR;
  vehicle::Scenario sc = vehicle::LoadScenario(src + "/data/scenarios/demo_drive.yaml");
  const OccupancyGrid grid = LoadRosMap(sc.map->path);
  const std::vector<float> distance = DistanceField(grid);
  const double half_width =
      vehicle::LoadVehicleConfig(src + "/data/configs/vehicle.yaml").half_width_m;
  sc.sim.sensors = vehicle::SensorSuite{};
  sc.sim.sensors.ground_truth_rate_hz = 0.0;
  vehicle::Simulator sim(sc.sim, sc.scene, sc.seed);
  sim.Reset(sc.start);
  double min_wall = 1e9, min_agent = 1e9;
  while (sim.time_s() < sc.duration_s - 1e-9) {
    const vehicle::DriveSegment c = sc.CommandAt(sim.time_s());
    sim.Step(c.v_mps, c.steer_rad);
    const vehicle::Pose2& p = sim.state().pose;
    const double half_l = 0.5 * sc.sim.nominal.wheelbase_m;
    const double cx = p.x_m + half_l * std::cos(p.yaw_rad),
                 cy = p.y_m + half_l * std::sin(p.yaw_rad);
    const auto cell = grid.WorldToCell(cx, cy);
    ASSERT_TRUE(cell.has_value()) << "left the map at t = " << sim.time_s();
    // Cell-centre distances are within half a cell diagonal of the true ones.
    const double d = distance[static_cast<size_t>(cell->row) * grid.width() + cell->col] -
                     0.71 * grid.resolution_m();
    min_wall = std::min(min_wall, d);
    for (int a = 0; a < sc.scene.num_agents(); ++a) {
      const Eigen::Vector2d q = sc.scene.AgentPosition(a, sim.time_s());
      min_agent = std::min(min_agent, std::hypot(q.x() - cx, q.y() - cy));
    }
  }
  EXPECT_GT(min_wall, half_width + 0.5);
  // Agents: the largest is the 0.9 x 1.8 m cart (half diagonal 1.01 m).
  EXPECT_GT(min_agent, half_width + 1.01);
  EXPECT_NEAR(sim.state().pose.x_m, 13.0, 0.1);  // ends on the west lane heading south
  EXPECT_NEAR(std::remainder(sim.state().pose.yaw_rad + M_PI / 2, 2 * M_PI), 0.0, 0.01);
}

}  // namespace
}  // namespace strnav::planning
