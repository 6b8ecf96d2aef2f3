// The navigator driven with scripted inputs and no simulator: the pose it is given (or
// the messages its localizer is fed) follow its own command through the kinematic
// bicycle (ideal actuators), obstacles are placed by the test.
#include "strnav/navigation/navigator.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <string>
#include <vector>

#include "strnav/optimization/fault_injection_qp.h"
#include "strnav/optimization/solver_registry.h"
#include "strnav/planning/map_generator.h"
#include "strnav/vehicle/ackermann.h"
#include "strnav/vehicle/models.h"

namespace strnav::navigation {
namespace {

using Eigen::Vector2d;

// A 30 m long room of the given width at 0.05 m, walls one cell thick, with an
// optional 2 x 2 m block (x in [20, 22], y in [0, 2]: against the bottom wall).
planning::OccupancyGrid Room(double width_m = 10.0, bool block = true) {
  planning::OccupancyGrid g(600, static_cast<int>(std::lround(width_m / 0.05)), 0.05, 0.0, 0.0);
  for (int c = 0; c < g.width(); ++c) {
    for (int r = 0; r < g.height(); ++r) {
      const bool wall = c == 0 || r == 0 || c == g.width() - 1 || r == g.height() - 1;
      const bool in_block = block && c >= 400 && c < 440 && r < 40;
      g.set({c, r}, wall || in_block ? planning::Cell::kOccupied : planning::Cell::kFree);
    }
  }
  return g;
}

NavigatorConfig Config(PoseSource source = PoseSource::kExternal) {
  NavigatorConfig c;
  c.vehicle.ackermann.wheelbase_m = 0.65;
  c.vehicle.ackermann.max_steer_rad = 0.52;
  c.vehicle.ackermann.max_speed_mps = 2.0;
  c.vehicle.half_width_m = 0.45;
  c.controller.vehicle = c.vehicle.ackermann;
  // Reproducible whatever the machine's load (as the CLI's simulations): a solve over
  // its budget is flagged, not a fallback. Under a loaded machine the wall-clock
  // budget turned solves into fallbacks, and the fallback counts below failed.
  c.controller.wall_clock_budget = false;
  c.speed_mps = 1.0;
  c.pose_source = source;
  return c;
}

// What a test saw of a run.
struct Trace {
  std::vector<Event> events;
  std::vector<TickOutput> ticks;
  vehicle::Pose2 pose;
  int Count(EventKind k) const {
    return static_cast<int>(
        std::count_if(events.begin(), events.end(), [k](const Event& e) { return e.kind == k; }));
  }
  const Event* First(EventKind k) const {
    for (const Event& e : events)
      if (e.kind == k) return &e;
    return nullptr;
  }
};

// Ticks the navigator at its control rate for up to max_s seconds (or until finished),
// the robot following its command exactly. `before` (t, pose) runs before each tick
// (obstacles, faults); with the localizer, wheel odometry and the gyro are fed at the
// tick rate from the kinematic motion. `before` may move the robot (a push).
Trace Drive(Navigator& nav, const NavigatorConfig& c, vehicle::Pose2 pose, double max_s,
            const std::function<void(double, vehicle::Pose2&)>& before = {}) {
  Trace run;
  const double dt = 1.0 / c.vehicle.control_rate_hz;
  double v = 0.0, steer = 0.0;
  for (int k = 0; k * dt <= max_s; ++k) {
    const double t = k * dt;
    if (before) before(t, pose);
    if (c.pose_source == PoseSource::kLocalizer) {
      msg::Odometry o;
      o.header.stamp_s = t;
      o.linear_velocity_mps.x() = v;
      o.angular_velocity_radps.z() = vehicle::YawRateFromSteering(c.vehicle.ackermann, v, steer);
      nav.AddOdometry(o);
      msg::Imu imu;
      imu.header.stamp_s = t;
      imu.angular_velocity_radps.z() = o.angular_velocity_radps.z();
      nav.AddImu(imu);
    }
    TickInput in;
    in.t_s = t;
    in.speed_mps = v;
    in.steer_rad = steer;
    if (c.pose_source == PoseSource::kExternal) in.pose = pose;
    TickOutput out = nav.Tick(in);
    run.events.insert(run.events.end(), out.events.begin(), out.events.end());
    run.ticks.push_back(out);
    if (out.mode == Mode::kFinished) break;
    v = out.v_mps;
    steer = std::clamp(out.steer_rad, -c.vehicle.ackermann.max_steer_rad,
                       c.vehicle.ackermann.max_steer_rad);
    pose = vehicle::KinematicStep(c.vehicle.ackermann, pose, v, steer, dt);
  }
  run.pose = pose;
  return run;
}

// The mode changes only with an event, and the events chain the modes.
void ExpectModesFollowEvents(const Trace& run) {
  Mode mode = Mode::kIdle;
  for (const TickOutput& out : run.ticks) {
    for (const Event& e : out.events) {
      ASSERT_EQ(e.from, mode) << ToString(e.kind) << " at " << e.t_s;
      mode = e.to;
    }
    ASSERT_EQ(out.mode, mode) << "at tick " << (&out - run.ticks.data());
  }
}

double DistanceTo(const vehicle::Pose2& p, const Vector2d& g) {
  return (Vector2d(p.x_m, p.y_m) - g).norm();
}

// A map whose free space runs to its edge (a cropped grid): the planned-on grid keeps
// the body on the map, as if a wall stood just beyond the edge.
TEST(NavigationMap, TheMapsEdgeIsAWall) {
  const planning::OccupancyGrid open(80, 60, 0.1, 0.0, 0.0);  // all free
  const NavigationMap map(open, 0.75);                        // 8 cells
  const planning::OccupancyGrid& g = map.inflated();
  for (int c = 0; c < 80; ++c) {
    for (int r = 0; r < 60; ++r) {
      const int edge = std::min({c, r, 79 - c, 59 - r});
      EXPECT_EQ(g.IsBlocked({c, r}), edge < 8) << c << ", " << r;
    }
  }
  // A wall inside the map inflates as before; the raw map is left as it is.
  planning::OccupancyGrid walled = open;
  walled.set({40, 30}, planning::Cell::kOccupied);
  const NavigationMap m2(walled, 0.75);
  EXPECT_TRUE(m2.inflated().IsBlocked({40, 38}));
  EXPECT_FALSE(m2.inflated().IsBlocked({40, 39}));
  EXPECT_FALSE(m2.raw().IsBlocked({0, 0}));
}

TEST(Navigator, DrivesItsGoalsAndSkipsTheUnreachableOne) {
  const NavigationMap map(Room(), 0.45 + 0.3);
  const NavigatorConfig c = Config();
  const vehicle::Pose2 start{3.0, 5.0, 0.0};
  Navigator nav(c, map, start);
  // Goal 2 lies inside the block: unreachable, skipped; goals 1 and 3 are reached.
  const std::vector<Vector2d> goals = {{12.0, 5.0}, {21.0, 1.0}, {26.0, 6.0}};
  nav.SetGoals(goals);
  const Trace run = Drive(nav, c, start, 120.0);
  ExpectModesFollowEvents(run);
  ASSERT_EQ(run.ticks.back().mode, Mode::kFinished);
  EXPECT_EQ(run.Count(EventKind::kGoalUnreachable), 1);
  EXPECT_EQ(run.First(EventKind::kGoalUnreachable)->leg, 1);
  ASSERT_EQ(run.Count(EventKind::kArrived), 2);
  EXPECT_EQ(run.events.back().kind, EventKind::kFinished);
  EXPECT_LT(DistanceTo(run.pose, goals[2]), 0.5);
  for (const Event& e : run.events) {
    if (e.kind == EventKind::kArrived) {
      EXPECT_LT(e.distance_m, 0.5);
    }
  }
  // A route per reached leg, with its reference starting where the robot stood.
  const Event* route = run.First(EventKind::kRoutePlanned);
  ASSERT_NE(route, nullptr);
  ASSERT_TRUE(route->reference);
  EXPECT_NEAR(route->reference->start_time_s(), 0.0, 1e-9);
  EXPECT_LT(DistanceTo(start, {route->path.front().x(), route->path.front().y()}), 1e-9);
  EXPECT_GT(nav.stats().solve_us.size(), 100u);
  EXPECT_EQ(nav.stats().fallbacks, 0);
  // Finished: it commands a stop and stays finished.
  TickInput in;
  in.t_s = 1e3;
  in.pose = run.pose;
  const TickOutput after = nav.Tick(in);
  EXPECT_EQ(after.mode, Mode::kFinished);
  EXPECT_EQ(after.v_mps, 0.0);
  EXPECT_TRUE(after.events.empty());
}

TEST(Navigator, WaitsForAnObstacleOnTheRouteAndGoesOnWhenItLeaves) {
  // A corridor 2.2 m wide: no detour gets round a person in it.
  const NavigationMap map(Room(2.2, false), 0.45 + 0.3);
  const NavigatorConfig c = Config();
  const vehicle::Pose2 start{3.0, 1.1, 0.0};
  Navigator nav(c, map, start);
  nav.SetGoals({{16.0, 1.1}});
  // A person stands on the route at x = 9 from t = 2 s to t = 12 s: the robot slows
  // down while the conflict is far, then stops and waits.
  double stopped_at = -1.0;
  const Trace run = Drive(nav, c, start, 60.0, [&](double t, const vehicle::Pose2& p) {
    std::vector<Obstacle> obs;
    if (t >= 2.0 && t < 12.0) obs.push_back({{9.0, 1.1}, Vector2d::Zero(), 0.3});
    nav.SetObstacles(obs);
    if (t > 2.0 && t < 12.0 && stopped_at < 0.0 && nav.mode() == Mode::kWaiting) stopped_at = p.x_m;
  });
  ExpectModesFollowEvents(run);
  EXPECT_EQ(run.Count(EventKind::kDetour), 0);
  ASSERT_GE(run.Count(EventKind::kWait) + run.Count(EventKind::kProtectiveStop), 1);
  EXPECT_GE(run.Count(EventKind::kResume), 1);
  ASSERT_GT(stopped_at, 0.0);
  // It stopped short of the person (centre 0.3 m, body D_s 0.45 m, body centre L/2 ahead).
  double closest = 1e9;
  for (size_t k = 0; k < run.ticks.size(); ++k) {
    const double t = k / c.vehicle.control_rate_hz;
    if (t >= 2.0 && t < 12.0) {
      const vehicle::Pose2& q = run.ticks[k].pose;
      const Vector2d centre =
          Vector2d(q.x_m, q.y_m) + 0.325 * Vector2d(std::cos(q.yaw_rad), std::sin(q.yaw_rad));
      closest = std::min(closest, (centre - Vector2d(9.0, 1.1)).norm() - 0.3 - 0.45);
    }
  }
  EXPECT_GT(closest, 0.1);
  // While it waits it commands no speed; after the person leaves it arrives.
  for (const TickOutput& out : run.ticks) {
    if (out.mode == Mode::kWaiting && out.protective_stop) {
      EXPECT_EQ(out.v_mps, 0.0);
    }
  }
  EXPECT_EQ(run.Count(EventKind::kArrived), 1);
  const Event* resume = run.First(EventKind::kResume);
  ASSERT_NE(resume, nullptr);
  EXPECT_GE(resume->t_s, 12.0);  // not before the way is clear
  EXPECT_GT(nav.stats().waits, 0);
}

TEST(Navigator, ProtectiveStopHaltsTheRobotAtOnce) {
  const NavigationMap map(Room(), 0.45 + 0.3);
  const NavigatorConfig c = Config();
  const vehicle::Pose2 start{3.0, 5.0, 0.0};
  Navigator nav(c, map, start);
  nav.SetGoals({{20.0, 6.0}});
  // At 5 s a person steps in 0.4 m ahead of the body.
  bool placed = false;
  Vector2d person;
  double closest = 1e9;
  const Trace run = Drive(nav, c, start, 8.0, [&](double t, const vehicle::Pose2& p) {
    const Vector2d heading(std::cos(p.yaw_rad), std::sin(p.yaw_rad));
    const Vector2d centre = Vector2d(p.x_m, p.y_m) + 0.325 * heading;
    if (t >= 5.0 && !placed) {
      placed = true;
      person = centre + (0.45 + 0.3 + 0.4) * heading;
      nav.SetObstacles({{person, Vector2d::Zero(), 0.3}});
    }
    if (placed) closest = std::min(closest, (centre - person).norm() - 0.3 - 0.45);
  });
  ExpectModesFollowEvents(run);
  const Event* stop = run.First(EventKind::kProtectiveStop);
  ASSERT_NE(stop, nullptr);
  EXPECT_NEAR(stop->t_s, 5.0, 1e-9);
  EXPECT_EQ(stop->to, Mode::kWaiting);
  for (const TickOutput& out : run.ticks) {
    if (out.protective_stop) {
      EXPECT_EQ(out.v_mps, 0.0);
    }
  }
  EXPECT_GE(nav.stats().protective_stops, 1);
  // From 1 m/s with 0.4 m to go it stops short of the person, and stays off it.
  EXPECT_GT(closest, 0.0);
}

TEST(Navigator, ManoeuvresOntoARouteBehindIt) {
  // A hall 3.5 m wide: too narrow to turn round forwards (the manoeuvres' turning
  // diameter is 2.8 m, the body keeps 0.55 m off the walls).
  const NavigationMap map(Room(3.5, false), 0.45 + 0.3);
  const NavigatorConfig c = Config();
  // The goal behind: the route leaves backwards.
  const vehicle::Pose2 start{6.0, 1.75, M_PI};
  Navigator nav(c, map, start);
  nav.SetGoals({{18.0, 1.75}});
  const Trace run = Drive(nav, c, start, 90.0);
  ExpectModesFollowEvents(run);
  const Event* manoeuvre = run.First(EventKind::kManeuverPlanned);
  ASSERT_NE(manoeuvre, nullptr);
  EXPECT_EQ(manoeuvre->t_s, 0.0);
  EXPECT_EQ(manoeuvre->to, Mode::kManeuvering);
  EXPECT_GE(manoeuvre->path.size(), 2u);
  bool reversed = false;
  for (const TickOutput& out : run.ticks) {
    if (out.mode == Mode::kManeuvering) {
      EXPECT_EQ(out.source, "maneuver");
      reversed = reversed || out.v_mps < -0.05;
    }
  }
  EXPECT_TRUE(reversed) << "a manoeuvre onto a route behind the robot uses the reverse gear";
  // Then the tracker takes over and arrives.
  const Event* route = run.First(EventKind::kRoutePlanned);
  ASSERT_NE(route, nullptr);
  EXPECT_EQ(route->from, Mode::kManeuvering);
  EXPECT_EQ(run.Count(EventKind::kArrived), 1);
  EXPECT_LT(DistanceTo(run.pose, {18.0, 1.75}), 0.5);
  EXPECT_EQ(nav.stats().maneuvers, 1);
}

// The smallest gap between the body disc and the map over a run (m, < 0: a collision).
double MinBodyGap(const Trace& run, const NavigationMap& map, const NavigatorConfig& c) {
  double gap = 1e9;
  for (const TickOutput& out : run.ticks) {
    gap = std::min(gap, map.smoother().Clearance(BodyCentre(c.vehicle.ackermann, out.pose)) -
                            c.vehicle.half_width_m);
  }
  return gap;
}

TEST(Navigator, DrivesAKinematicRouteWhereNoSmoothRouteExists) {
  // A generated maze (passages 1.2-2.0 m): the route from the west side to the south-west
  // corner turns through a passage no curve of the route curvature fits (the smoother
  // says where), so the navigator plans Hybrid A* forward and reverse to the goal.
  planning::GeneratedMapOptions g;
  g.kind = planning::MapKind::kMaze;
  g.seed = 1;
  const NavigationMap map(planning::GenerateMap(g), 0.45 + 0.3);
  const NavigatorConfig c = Config();
  const vehicle::Pose2 start{1.375, 9.525, 2.440517};
  const Vector2d goal(1.075, 1.125);
  Navigator nav(c, map, start);
  nav.SetGoals({goal});
  const Trace run = Drive(nav, c, start, 120.0);
  ExpectModesFollowEvents(run);
  const Event* kinematic = run.First(EventKind::kKinematicRoute);
  ASSERT_NE(kinematic, nullptr);
  EXPECT_NE(kinematic->text.find("no smooth route"), std::string::npos) << kinematic->text;
  EXPECT_GE(kinematic->path.size(), 10u);
  EXPECT_GE(nav.stats().kinematic_routes, 1);
  bool reversed = false;
  for (const TickOutput& out : run.ticks) reversed = reversed || out.v_mps < -0.05;
  EXPECT_TRUE(reversed) << "the kinematic route turns with the reverse gear";
  EXPECT_EQ(run.Count(EventKind::kArrived), 1);
  EXPECT_LT(DistanceTo(run.pose, goal), 0.5);
  EXPECT_GT(MinBodyGap(run, map, c), 0.05);
}

TEST(Navigator, StopsAndPlansTheLegAgainWhenPushedOffTheRoute) {
  const NavigationMap map(Room(10.0, false), 0.45 + 0.3);
  const NavigatorConfig c = Config();
  const vehicle::Pose2 start{3.0, 5.0, 0.0};
  Navigator nav(c, map, start);
  nav.SetGoals({{25.0, 5.0}});
  bool pushed = false;
  const Trace run = Drive(nav, c, start, 60.0, [&](double t, vehicle::Pose2& pose) {
    if (t >= 6.0 && !pushed) {  // 0.5 m sideways: more than 0.75 of the 0.3 m margin
      pose.y_m += 0.5;
      pushed = true;
    }
  });
  ExpectModesFollowEvents(run);
  const Event* off = run.First(EventKind::kRouteOffTrack);
  ASSERT_NE(off, nullptr);
  EXPECT_NEAR(off->t_s, 6.0, 0.05);
  EXPECT_EQ(off->to, Mode::kStoppingToReplan);
  EXPECT_EQ(run.Count(EventKind::kRouteOffTrack), 1);
  EXPECT_EQ(nav.stats().route_replans, 1);
  // Stopped, then a route from where it stands.
  int planned_after = 0;
  for (const Event& e : run.events)
    planned_after += e.kind == EventKind::kRoutePlanned && e.t_s > off->t_s;
  EXPECT_EQ(planned_after, 1);
  for (const TickOutput& out : run.ticks) {
    if (out.mode == Mode::kStoppingToReplan) {
      EXPECT_EQ(out.v_mps, 0.0);
    }
  }
  EXPECT_EQ(run.Count(EventKind::kArrived), 1);
  EXPECT_LT(DistanceTo(run.pose, {25.0, 5.0}), 0.5);
}

TEST(Navigator, StopsWhenLocalizationIsLost) {
  const NavigationMap map(Room(), 0.45 + 0.3);
  const NavigatorConfig c = Config(PoseSource::kLocalizer);
  const vehicle::Pose2 start{3.0, 5.0, 0.0};
  Navigator nav(c, map, start);
  nav.SetGoals({{20.0, 6.0}});
  // Odometry and the gyro come, no scan: the map layer never matches, and after
  // lost_after_s (1 s) the localizer is lost: the robot stops and waits.
  const Trace run = Drive(nav, c, start, 4.0);
  ExpectModesFollowEvents(run);
  const Event* lost = run.First(EventKind::kLocalization);
  ASSERT_NE(lost, nullptr);
  EXPECT_EQ(lost->text, "localization lost");
  EXPECT_GT(lost->t_s, 1.0);
  EXPECT_LT(lost->t_s, 1.1);
  EXPECT_EQ(nav.stats().localization_losses, 1);
  // From the loss on the command is a stop.
  for (size_t k = 0; k < run.ticks.size(); ++k) {
    if (k / c.vehicle.control_rate_hz > lost->t_s) {
      EXPECT_EQ(run.ticks[k].v_mps, 0.0) << k;
      EXPECT_EQ(run.ticks[k].mode, Mode::kWaiting) << k;
    }
  }
  // Before it, the pose was dead reckoning on the odometry: it moved.
  EXPECT_GT(run.ticks[25].pose.x_m, start.x_m);
  // It does not set off again while lost (no obstacle to wait for: the wait holds).
  EXPECT_EQ(run.Count(EventKind::kResume), 0);
  ASSERT_NE(nav.localizer(), nullptr);
  EXPECT_EQ(nav.localizer()->status(), estimation::LocalizationStatus::kLost);
}

TEST(Navigator, FallsBackWhenTheSolverFailsAndSolvesAgain) {
  static bool failing = false;
  opt::RegisterQpSolver(
      "navigator_test_flaky",
      [] { return std::make_unique<opt::FaultInjectionQpSolver>(&failing); }, true);
  const NavigationMap map(Room(), 0.45 + 0.3);
  NavigatorConfig c = Config();
  c.controller.solver = "navigator_test_flaky";
  const vehicle::Pose2 start{3.0, 5.0, 0.0};
  Navigator nav(c, map, start);
  nav.SetGoals({{20.0, 6.0}});
  const Trace run = Drive(nav, c, start, 40.0,
                          [&](double t, const vehicle::Pose2&) { failing = t >= 3.0 && t < 4.0; });
  failing = false;
  ExpectModesFollowEvents(run);
  const Event* fallback = run.First(EventKind::kControllerFallback);
  ASSERT_NE(fallback, nullptr);
  EXPECT_NEAR(fallback->t_s, 3.0, 1e-9);
  const Event* again = run.First(EventKind::kControllerSolving);
  ASSERT_NE(again, nullptr);
  EXPECT_NEAR(again->t_s, 4.0, 0.05);
  EXPECT_NEAR(nav.stats().fallbacks, 30, 1);  // one second at 30 Hz
  for (size_t k = 0; k < run.ticks.size(); ++k) {
    const double t = k / c.vehicle.control_rate_hz;
    if (t > 3.01 && t < 3.99) {
      EXPECT_NE(run.ticks[k].source, "optimal") << t;
    }
    if (t > 4.1 && run.ticks[k].mode == Mode::kTracking) {
      EXPECT_EQ(run.ticks[k].source, "optimal") << t;
    }
  }
  EXPECT_EQ(run.Count(EventKind::kArrived), 1);
}

TEST(Navigator, RejectsInvalidConfigurationsNamingTheField) {
  const NavigationMap map(Room(), 0.75);
  NavigatorConfig c = Config();
  c.speed_mps = 3.0;  // above max_speed_mps
  try {
    Navigator nav(c, map, {3.0, 5.0, 0.0});
    FAIL() << "accepted speed_mps 3";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("speed_mps"), std::string::npos) << e.what();
  }
  c = Config();
  c.margin_m = std::nan("");
  EXPECT_THROW(Navigator(c, map, {3.0, 5.0, 0.0}), std::invalid_argument);
  EXPECT_THROW(NavigationMap(Room(), -1.0), std::invalid_argument);
  // The same rules from a YAML file, naming the line.
  const std::string path = ::testing::TempDir() + "/navigator_bad.yaml";
  {
    std::FILE* f = std::fopen(path.c_str(), "w");
    std::fputs("speed_mps: 1.5\ncontroller:\n  horizon: 0\n", f);
    std::fclose(f);
  }
  try {
    LoadNavigatorConfig(path);
    FAIL() << "accepted horizon 0";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(":3: controller.horizon: 0 is not >= 1"),
              std::string::npos)
        << e.what();
  }
  // The map must be inflated by the half-width + margin, the start lie on it.
  c = Config();
  EXPECT_THROW(Navigator(c, NavigationMap(Room(), 0.5), {3.0, 5.0, 0.0}), std::invalid_argument);
  EXPECT_THROW(Navigator(c, map, {-3.0, 5.0, 0.0}), std::invalid_argument);
  // A bad tick is refused before anything changes: an external pose source needs the
  // pose, time may not go backwards, no NaN.
  Navigator nav(c, map, {3.0, 5.0, 0.0});
  EXPECT_EQ(nav.localizer(), nullptr);
  nav.SetGoals({{10.0, 5.0}});
  TickInput in;
  EXPECT_THROW(nav.Tick(in), std::invalid_argument);
  in.pose = vehicle::Pose2{3.0, 5.0, 0.0};
  in.t_s = 1.0;
  const TickOutput first = nav.Tick(in);
  ASSERT_FALSE(first.events.empty());
  EXPECT_EQ(first.events.front().kind, EventKind::kRoutePlanned);
  in.t_s = 0.5;
  EXPECT_THROW(nav.Tick(in), std::invalid_argument);
  in.t_s = 1.1;
  in.speed_mps = std::nan("");
  EXPECT_THROW(nav.Tick(in), std::invalid_argument);
  in.speed_mps = 0.0;
  EXPECT_EQ(nav.Tick(in).mode, Mode::kTracking);  // the refused ticks changed nothing
}

TEST(Navigator, NewGoalsReplaceTheLegAtTheNextTick) {
  const NavigationMap map(Room(), 0.45 + 0.3);
  const NavigatorConfig c = Config();
  const vehicle::Pose2 start{3.0, 5.0, 0.0};
  Navigator nav(c, map, start);
  nav.SetGoals({{26.0, 5.0}});
  bool replaced = false;
  const Trace run = Drive(nav, c, start, 60.0, [&](double t, const vehicle::Pose2&) {
    if (t >= 3.0 && !replaced) {
      replaced = true;
      nav.SetGoals({{10.0, 8.0}});
    }
  });
  ExpectModesFollowEvents(run);
  ASSERT_EQ(run.Count(EventKind::kRoutePlanned), 2);
  EXPECT_EQ(run.Count(EventKind::kArrived), 1);
  EXPECT_LT(DistanceTo(run.pose, {10.0, 8.0}), 0.5);
}

}  // namespace
}  // namespace strnav::navigation
