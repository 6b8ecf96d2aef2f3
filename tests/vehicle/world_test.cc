#include "strnav/vehicle/world.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

namespace strnav::vehicle {
namespace {

const Eigen::Vector3d kX(1, 0, 0);

TEST(Scene, AnalyticHitsOnEachShape) {
  Scene scene(Scene::Options{false, 0.2, 1.0});
  Box box;
  box.center_m = {5, 0, 1};
  box.size_m = {2, 2, 2};
  box.yaw_rad = M_PI / 4;  // a diamond: its corner faces the ray at x = 5 - sqrt(2)
  scene.AddBox(box);
  EXPECT_NEAR(scene.Cast({0, 0, 1}, kX, 20, 0).range_m, 5 - std::sqrt(2.0), 1e-12);
  Cylinder c;
  c.x_m = 3, c.y_m = 4, c.radius_m = 0.5, c.height_m = 1.5;
  scene.AddCylinder(c);
  EXPECT_NEAR(scene.Cast({0, 4, 1}, kX, 20, 0).range_m, 2.5, 1e-12);
  // Over the top: at z 1.6 the ray misses it.
  EXPECT_EQ(scene.Cast({0, 4, 1.6}, kX, 20, 0).kind, HitKind::kNone);
  ExtrudedPolygon p;  // an L shape
  p.points_m = {{0, 8}, {4, 8}, {4, 9}, {1, 9}, {1, 12}, {0, 12}};
  p.height_m = 1;
  scene.AddPolygon(p);
  // From (3, 11) going -x: the concave part is empty until x = 1.
  const RayHit h = scene.Cast({3, 11, 0.5}, -kX, 20, 0);
  EXPECT_NEAR(h.range_m, 2.0, 1e-12);
  EXPECT_EQ(h.kind, HitKind::kObject);
  EXPECT_EQ(h.index, 2);
  // Down onto the top cap.
  EXPECT_NEAR(scene.Cast({0.5, 10, 3}, {0, 0, -1}, 20, 0).range_m, 2.0, 1e-12);
  // Inside a solid: range 0.
  EXPECT_EQ(scene.Cast({5, 0, 1}, kX, 20, 0).range_m, 0.0);
  // Beyond max range: no hit.
  EXPECT_EQ(scene.Cast({0, 0, 1}, kX, 3.0, 0).range_m, kNoHit);
}

TEST(Scene, RasterColumnsAndGround) {
  Scene scene;
  RasterColumns r;
  r.width = 40, r.height = 20, r.resolution_m = 0.25, r.origin_x_m = -1, r.origin_y_m = -2;
  r.height_m = 1.0;
  r.occupied.assign(40 * 20, 0);
  for (int j = 0; j < 20; ++j) r.occupied[j * 40 + 30] = 1;  // a wall at x = -1 + 7.5 = 6.5
  scene.SetRaster(r);
  RayHit h = scene.Cast({0, 0, 0.5}, kX, 20, 0);
  EXPECT_NEAR(h.range_m, 6.5, 1e-12);
  EXPECT_EQ(h.kind, HitKind::kColumn);
  EXPECT_EQ(h.index, 8 * 40 + 30);  // row of y = 0: (0 + 2) / 0.25 = 8
  // Above the wall: the ray goes on (no ground hit as it rises).
  EXPECT_EQ(scene.Cast({0, 0, 1.5}, kX, 20, 0).kind, HitKind::kNone);
  // Down-looking ray: the ground at range z / sin(angle).
  const double a = 0.2;
  h = scene.Cast({0, 0, 0.5}, {-std::cos(a), 0, -std::sin(a)}, 20, 0);
  EXPECT_EQ(h.kind, HitKind::kGround);
  EXPECT_NEAR(h.range_m, 0.5 / std::sin(a), 1e-12);
  // Falling onto the wall's top: from z 2 aimed to land at x = 6.6 on z = 1.
  const Eigen::Vector3d d = Eigen::Vector3d(6.6, 0, -1).normalized();
  EXPECT_NEAR(scene.Cast({0, 0, 2}, d, 20, 0).range_m, std::hypot(6.6, 1.0), 1e-9);
}

TEST(Scene, MovingObstaclePositions) {
  Scene scene;
  MovingObstacle a;
  a.motion.start_m = {1, 2};
  a.motion.velocity_mps = {0.5, -1};
  scene.AddAgent(a);
  MovingObstacle loop;
  loop.motion.kind = AgentMotion::Kind::kWaypoints;
  loop.motion.waypoints_m = {{0, 0}, {4, 0}, {4, 3}};  // closed: 4 + 3 + 5 = 12 m
  loop.motion.speed_mps = 2.0;
  loop.motion.loop = true;
  scene.AddAgent(loop);
  MovingObstacle stop = loop;
  stop.motion.loop = false;
  stop.shape = MovingObstacle::Shape::kBox;
  stop.box.size_m = {1, 1, 1};
  stop.box.center_m.z() = 0.5;
  scene.AddAgent(stop);

  EXPECT_TRUE(scene.AgentPosition(0, 4.0).isApprox(Eigen::Vector2d(3, -2)));
  EXPECT_TRUE(scene.AgentPosition(1, 1.0).isApprox(Eigen::Vector2d(2, 0)));
  EXPECT_TRUE(scene.AgentPosition(1, 2.5).isApprox(Eigen::Vector2d(4, 1)));
  // 9.5 s: 19 m = one lap (12) + 7 m: the end of the second leg (4, 3).
  EXPECT_TRUE(scene.AgentPosition(1, 9.5).isApprox(Eigen::Vector2d(4, 3)));
  // On the closing leg (4, 3) -> (0, 0), 2.5 m along it at t = 4.75 s.
  EXPECT_TRUE(scene.AgentPosition(1, 4.75).isApprox(Eigen::Vector2d(2, 1.5)));
  EXPECT_TRUE(scene.AgentPosition(2, 100.0).isApprox(Eigen::Vector2d(4, 3)));
  // A ray meets the box agent where it is at that time: at t = 1 its centre is (2, 0).
  const RayHit h = scene.Cast({2, -5, 0.5}, {0, 1, 0}, 20, 1.0);
  EXPECT_EQ(h.kind, HitKind::kAgent);
  EXPECT_NEAR(h.range_m, 4.5, 1e-12);
  EXPECT_THROW(scene.AddAgent([] {
    MovingObstacle bad;
    bad.motion.kind = AgentMotion::Kind::kWaypoints;
    bad.motion.waypoints_m = {{1, 1}};
    return bad;
  }()),
               std::invalid_argument);
}

TEST(Scene, AgentMotionCanBeReplaced) {
  Scene scene;
  MovingObstacle a;
  a.cylinder.radius_m = 0.3;
  a.cylinder.height_m = 1.7;
  a.motion.start_m = {1e6, 1e6};  // parked far away
  const int id = scene.AddAgent(a);
  EXPECT_NE(scene.Cast({0, 0, 0.5}, {1, 0, 0}, 20, 3.0).kind, HitKind::kAgent);
  // Re-aimed: through (5, 0) at t = 3 s, walking +y at 0.5 m/s.
  AgentMotion m;
  m.velocity_mps = {0, 0.5};
  m.start_m = Eigen::Vector2d(5, 0) - 3.0 * m.velocity_mps;
  scene.SetAgentMotion(id, m);
  EXPECT_TRUE(scene.AgentPosition(id, 3.0).isApprox(Eigen::Vector2d(5, 0)));
  RayHit h = scene.Cast({0, 0, 0.5}, {1, 0, 0}, 20, 3.0);
  EXPECT_EQ(h.kind, HitKind::kAgent);
  EXPECT_NEAR(h.range_m, 4.7, 1e-9);
  // One second later it has walked 0.5 m off the ray's line, past its radius.
  EXPECT_NE(scene.Cast({0, 0, 0.5}, {1, 0, 0}, 20, 4.0).kind, HitKind::kAgent);
  // Waypoints work too; bad motions and unknown ids are refused, the motion kept.
  AgentMotion loop;
  loop.kind = AgentMotion::Kind::kWaypoints;
  loop.waypoints_m = {{0, 0}, {2, 0}};
  loop.speed_mps = 1.0;
  scene.SetAgentMotion(id, loop);
  EXPECT_TRUE(scene.AgentPosition(id, 1.0).isApprox(Eigen::Vector2d(1, 0)));
  AgentMotion bad = loop;
  bad.waypoints_m = {{1, 1}};
  EXPECT_THROW(scene.SetAgentMotion(id, bad), std::invalid_argument);
  bad = m;
  bad.velocity_mps.x() = std::nan("");
  EXPECT_THROW(scene.SetAgentMotion(id, bad), std::invalid_argument);
  EXPECT_TRUE(scene.AgentPosition(id, 1.0).isApprox(Eigen::Vector2d(1, 0)));
  EXPECT_THROW(scene.SetAgentMotion(1, m), std::out_of_range);
  EXPECT_THROW(scene.SetAgentMotion(-1, m), std::out_of_range);
}

// A seeded random scene with every kind of object, a turned raster and an agent.
Scene RandomScene(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> ux(-5, 25), uy(-5, 15), uz(0, 3), u01(0, 1);
  Scene scene(Scene::Options{true, 0.2, 1.5});
  for (int k = 0; k < 30; ++k) {
    Box b;
    b.center_m = {ux(rng), uy(rng), 0.3 + uz(rng) * 0.5};
    b.size_m = {0.2 + u01(rng) * 2, 0.2 + u01(rng) * 2, 0.2 + u01(rng) * 2};
    b.yaw_rad = u01(rng) * 6;
    scene.AddBox(b);
  }
  for (int k = 0; k < 20; ++k) {
    Cylinder c;
    c.x_m = ux(rng), c.y_m = uy(rng), c.radius_m = 0.1 + u01(rng), c.height_m = 0.5 + uz(rng);
    c.z_min_m = u01(rng) * 0.5;
    scene.AddCylinder(c);
  }
  for (int k = 0; k < 10; ++k) {  // star-shaped (non-convex) prisms
    ExtrudedPolygon p;
    const double cx = ux(rng), cy = uy(rng);
    for (int v = 0; v < 10; ++v) {
      const double r = (v % 2 ? 0.4 : 1.2) * (0.5 + u01(rng)), a = v * M_PI / 5;
      p.points_m.emplace_back(cx + r * std::cos(a), cy + r * std::sin(a));
    }
    p.height_m = 0.5 + uz(rng);
    scene.AddPolygon(p);
  }
  RasterColumns r;
  r.width = 120, r.height = 90, r.resolution_m = 0.1, r.origin_x_m = 2, r.origin_y_m = -3;
  r.origin_yaw_rad = 0.3, r.height_m = 1.7;
  r.occupied.resize(120 * 90);
  for (auto& c : r.occupied) c = u01(rng) < 0.03;
  scene.SetRaster(r);
  MovingObstacle a;
  a.motion.start_m = {5, 5};
  a.motion.velocity_mps = {1, 0.2};
  scene.AddAgent(a);
  for (int k = 0; k < 4; ++k) {  // boxes pacing between random points
    MovingObstacle b;
    b.shape = MovingObstacle::Shape::kBox;
    b.box.size_m = {0.5 + u01(rng), 0.5 + u01(rng), 1.0};
    b.box.center_m.z() = 0.5;
    b.box.yaw_rad = u01(rng) * 3;
    b.motion.kind = AgentMotion::Kind::kWaypoints;
    b.motion.waypoints_m = {{ux(rng), uy(rng)}, {ux(rng), uy(rng)}, {ux(rng), uy(rng)}};
    b.motion.speed_mps = 1.5;
    scene.AddAgent(b);
  }
  return scene;
}

TEST(Scene, GridCastEqualsBruteForceOnRandomRays) {
  std::mt19937_64 rng(20240611);
  const Scene scene = RandomScene(rng);
  std::uniform_real_distribution<double> ux(-5, 25), uy(-5, 15), uz(0, 3), u01(0, 1);
  int hits = 0, columns = 0, objects = 0, agents = 0;
  for (int n = 0; n < 5000; ++n) {
    const Eigen::Vector3d o(ux(rng), uy(rng), uz(rng));
    Eigen::Vector3d d(u01(rng) - 0.5, u01(rng) - 0.5, 0.3 * (u01(rng) - 0.5));
    d.normalize();
    const double t = u01(rng) * 5;
    const RayHit fast = scene.Cast(o, d, 30, t);
    const RayHit slow = scene.CastBruteForce(o, d, 30, t);
    ASSERT_EQ(fast.kind, slow.kind) << "ray " << n << " " << fast.range_m << " " << slow.range_m;
    if (slow.kind == HitKind::kNone) continue;
    ASSERT_NEAR(fast.range_m, slow.range_m, 1e-9) << "ray " << n;
    ASSERT_EQ(fast.index, slow.index) << "ray " << n;
    ++hits;
    columns += slow.kind == HitKind::kColumn;
    objects += slow.kind == HitKind::kObject;
    agents += slow.kind == HitKind::kAgent;
  }
  // The test means something only if every kind of hit occurs often.
  EXPECT_GT(hits, 3000);
  EXPECT_GT(columns, 300);
  EXPECT_GT(objects, 300);
  EXPECT_GT(agents, 50);
}

// A long thin scene (two pillars 1e6 m apart along y, none apart along x) with 1 mm grid
// cells asked for has a grid of at most 4096 cells a side (its cells used to be sized by
// the area alone: 1e9 rows, 8 GB of cell offsets) and casts as the brute force does.
TEST(Scene, ALongThinSceneHasABoundedGrid) {
  Scene::Options options;
  options.grid_cell_m = 1e-3;
  Scene scene(options);
  for (const double y : {0.0, 1e6}) {
    Cylinder c;
    c.x_m = 0.0;
    c.y_m = y;
    c.radius_m = 0.001;
    c.height_m = 2.0;
    scene.AddCylinder(c);
  }
  const auto [columns, rows] = scene.grid_size();
  EXPECT_EQ(columns, 1);
  EXPECT_LE(rows, 4096);
  EXPECT_GE(rows, 4000);
  for (const double y : {-1.0, 1e6 - 1.0}) {
    const Eigen::Vector3d o(0.0, y, 1.0), d(0.0, 1.0, 0.0);
    const RayHit fast = scene.Cast(o, d, 30, 0.0);
    const RayHit slow = scene.CastBruteForce(o, d, 30, 0.0);
    ASSERT_EQ(fast.kind, HitKind::kObject);
    EXPECT_EQ(fast.kind, slow.kind);
    EXPECT_NEAR(fast.range_m, slow.range_m, 1e-6);
    EXPECT_NEAR(fast.range_m, 0.999, 1e-6);
  }
}

TEST(Scene, FanEqualsRayByRayCasts) {
  std::mt19937_64 rng(77);
  const Scene scene = RandomScene(rng);
  std::uniform_real_distribution<double> ux(-5, 25), uy(-5, 15), uz(0, 3), u01(0, 1);
  std::vector<Eigen::Vector3d> dirs(16);
  std::vector<RayHit> fan(16);
  AgentSnapshot agents;
  int compared = 0, hits = 0, agent_hits = 0;
  for (int n = 0; n < 600; ++n) {
    const Eigen::Vector3d o(ux(rng), uy(rng), uz(rng));
    const double az = u01(rng) * 2 * M_PI, t = u01(rng) * 5;
    // Every third fan is tilted (its rays do not share an azimuth): the fallback path.
    const double tilt = n % 3 == 0 ? 0.2 : 0.0;
    for (int k = 0; k < 16; ++k) {
      const double el = (-15 + 2 * k) * M_PI / 180;
      dirs[k] = Eigen::Vector3d(std::cos(el) * std::cos(az + tilt * k),
                                std::cos(el) * std::sin(az + tilt * k), std::sin(el));
    }
    scene.AgentPositions(t, &agents);
    scene.CastFan(o, dirs.data(), 16, 40.0, agents, fan.data());
    for (int k = 0; k < 16; ++k) {
      const RayHit one = scene.Cast(o, dirs[k], 40.0, t);
      ASSERT_EQ(fan[k].kind, one.kind) << "fan " << n << " ray " << k;
      ASSERT_EQ(fan[k].index, one.index) << "fan " << n << " ray " << k;
      if (one.kind != HitKind::kNone) {
        ASSERT_NEAR(fan[k].range_m, one.range_m, 1e-9);
        ++hits;
        agent_hits += one.kind == HitKind::kAgent;
      }
      ++compared;
    }
  }
  EXPECT_EQ(compared, 9600);
  EXPECT_GT(hits, 6000);
  EXPECT_GT(agent_hits, 100);
}

}  // namespace
}  // namespace strnav::vehicle
