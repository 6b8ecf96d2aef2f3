#include "strnav/vehicle/tracking_floor.h"

#include <cmath>
#include <stdexcept>
#include <vector>

#include <gtest/gtest.h>

#include "strnav/vehicle/closed_loop.h"
#include "strnav/vehicle/reference.h"
#include "strnav/vehicle/tracking.h"

namespace strnav::vehicle {
namespace {

AckermannParams Nominal() { return AckermannParams{}; }

// A curvature the ideal plant can hold: the steady commands follow the circle, so
// the floor is the polyline's own discretization error.
TEST(TrackingFloor, CircleOnTheIdealPlantIsFollowedExactly) {
  const ReferenceTrajectory ref = MakeCircle(1.1, 0.01, 3.0);
  FloorOptions o;
  o.max_iterations = 10;
  o.max_window_s = 4.0;
  const FloorResult f = BestOpenLoopCrosstrack(ref, IdealProfile().plant, Nominal(), o);
  EXPECT_LT(f.rmse_crosstrack_m, 1e-3);
  EXPECT_EQ(
      f.ticks,
      static_cast<int>(std::floor((ref.end_time_s() - ref.start_time_s()) * 30.0 + 1e-9)) + 1);
  // No straight stretch: windows of at most max_window_s.
  ASSERT_GE(f.windows.size(), 2u);
  for (const FloorWindow& w : f.windows) EXPECT_LE(w.t1_s - w.t0_s, o.max_window_s + 1e-9);
}

// The realistic plant starts on a straight line with its steering offset (0.01 rad)
// not yet compensated, as the closed loop does: the optimized commands cancel it.
TEST(TrackingFloor, StraightLineOnTheRealisticPlantCancelsTheOffset) {
  std::vector<ReferenceState> samples;
  for (int i = 0; i <= 600; ++i) {
    ReferenceState s;
    s.t_s = 0.01 * i;
    s.x_m = 1.1 * s.t_s;
    s.v_mps = 1.1;
    s.s_m = s.x_m;
    samples.push_back(s);
  }
  const ReferenceTrajectory ref(samples, "line");
  FloorOptions o;
  o.max_iterations = 10;
  const FloorResult f = BestOpenLoopCrosstrack(ref, RealisticProfile().plant, Nominal(), o);
  // Holding a zero command lets the offset curve the path away.
  std::vector<double> zero(f.ticks, 0.0);
  const FloorResult z =
      BestOpenLoopCrosstrack(ref, RealisticProfile().plant, Nominal(), o, {{"zero", zero, {}}});
  ASSERT_EQ(z.start_rmse_m.size(), 1u);
  EXPECT_GT(z.start_rmse_m[0].second, 0.02);
  EXPECT_LT(f.rmse_crosstrack_m, 2e-3);
  EXPECT_LT(z.rmse_crosstrack_m, 2e-3);
  EXPECT_EQ(f.windows.size(), 2u);  // split at the middle of the straight
}

// The corners of a 4 m square: the windows split at the middles of the sides (three
// corner windows and the two half-sides at the ends), the hand-ons land back on the
// path, the floor beats the controller it starts from.
TEST(TrackingFloor, SquareOnTheIdealPlantBeatsTheController) {
  const double side = 4.0;
  const ReferenceTrajectory ref = MakeSquare(1.1, 0.01, side);
  ControllerConfig c;
  c.controller = ControllerKind::kAgmpc;
  auto ctrl = CreateController(c);
  ClosedLoopOptions lo;
  const LoopResult loop = RunClosedLoop(ref, *ctrl, IdealProfile(), c.vehicle, lo);
  ASSERT_TRUE(loop.metrics.completed) << loop.metrics.failure;
  FloorStart start{"agmpc", {}, {}};
  for (const auto& s : loop.samples) {
    start.steer_commands_rad.push_back(s.command.steer_rad);
    start.speed_commands_mps.push_back(s.command.v_mps);
  }
  FloorOptions o;
  o.max_iterations = 20;
  const FloorResult f = BestOpenLoopCrosstrack(ref, IdealProfile().plant, c.vehicle, o, {start});
  ASSERT_EQ(f.windows.size(), 5u);
  EXPECT_NEAR(f.windows[1].t0_s, 0.5 * side / 1.1, 0.1);
  EXPECT_NEAR(f.windows[1].t1_s, 1.5 * side / 1.1, 0.1);
  EXPECT_LT(f.windows[0].sum_sq_crosstrack_m2, 1e-6);  // a straight half-side
  for (const FloorWindow& w : f.windows) {
    EXPECT_LT(w.terminal_distance_m, 0.01);
    EXPECT_LT(std::abs(w.terminal_heading_rad), 0.01);
  }
  // The start's replay is the noise-free closed loop itself (deterministic plant; the
  // loop may run a few ticks past the reference's end to reach it).
  ASSERT_EQ(f.start_rmse_m.size(), 1u);
  EXPECT_NEAR(f.start_rmse_m[0].second, loop.metrics.rmse_crosstrack_m,
              1e-2 * loop.metrics.rmse_crosstrack_m);
  EXPECT_LT(f.rmse_crosstrack_m, 0.97 * f.start_rmse_m[0].second);
  EXPECT_TRUE(f.kept_start.empty()) << f.kept_start;
  EXPECT_LT(f.rmse_crosstrack_m, loop.metrics.rmse_crosstrack_m);
  // The windows ran in sequence: the continuous replay is their sum (up to the
  // windows' hinted projection).
  EXPECT_NEAR(f.rmse_crosstrack_m, f.windows_rmse_crosstrack_m, 1e-6);
  // The commands respect the bound.
  for (double u : f.steer_commands_rad) EXPECT_LE(std::abs(u), c.vehicle.max_steer_rad + 1e-12);
}

// Without a hand-on penalty the windows report zero hand-on errors, not NaN.
TEST(TrackingFloor, NoHandOnPenaltyReportsFiniteFigures) {
  const ReferenceTrajectory ref = MakeCircle(1.1, 0.01, 3.0);
  FloorOptions o;
  o.max_iterations = 3;
  o.max_window_s = 4.0;
  o.terminal_s = 0.0;
  const FloorResult f = BestOpenLoopCrosstrack(ref, IdealProfile().plant, Nominal(), o);
  ASSERT_GE(f.windows.size(), 2u);
  for (const FloorWindow& w : f.windows) {
    EXPECT_EQ(w.terminal_distance_m, 0.0);
    EXPECT_EQ(w.terminal_heading_rad, 0.0);
    EXPECT_TRUE(std::isfinite(w.sum_sq_crosstrack_m2));
  }
  EXPECT_LT(f.rmse_crosstrack_m, 1e-3);
}

// The starts and restarts of a window run on several threads with the same result, to
// the bit, as on one (each optimization is alone; the best is taken in their order).
TEST(TrackingFloor, ThreadsDoNotChangeTheResult) {
  const ReferenceTrajectory ref = MakeSquare(1.1, 0.01, 4.0);
  std::vector<FloorStart> starts;
  for (const char* name : {"agmpc", "mpc"}) {
    ControllerConfig c;
    c.controller = ControllerKindFromName(name);
    auto ctrl = CreateController(c);
    const LoopResult loop = RunClosedLoop(ref, *ctrl, IdealProfile(), c.vehicle, {});
    ASSERT_TRUE(loop.metrics.completed) << loop.metrics.failure;
    FloorStart st{name, {}, {}};
    for (const auto& s : loop.samples) {
      st.steer_commands_rad.push_back(s.command.steer_rad);
      st.speed_commands_mps.push_back(s.command.v_mps);
    }
    starts.push_back(std::move(st));
  }
  starts.push_back({"zero", std::vector<double>(10, 0.0), {}});  // the rest steady
  FloorOptions o;
  o.max_iterations = 5;
  const FloorResult plain = BestOpenLoopCrosstrack(ref, IdealProfile().plant, Nominal(), o, starts);
  o.restarts = 5;  // two rounds
  const FloorResult one = BestOpenLoopCrosstrack(ref, IdealProfile().plant, Nominal(), o, starts);
  // The restarts keep only what lowers a window's cost (its errors and hand-on penalty);
  // the ones that won are counted and named.
  ASSERT_EQ(plain.windows.size(), one.windows.size());
  int improved = 0;
  for (size_t w = 0; w < one.windows.size(); ++w) {
    improved += one.windows[w].restarts_improved;
    EXPECT_EQ(one.windows[w].best_start.rfind("restart ", 0) == 0,
              one.windows[w].restarts_improved > 0);
    // The first window's starts begin where they did (later ones where the restarts'
    // hand-ons left them).
    if (w == 0) {
      EXPECT_EQ(one.windows[w].sum_sq_by_start, plain.windows[w].sum_sq_by_start);
    }
    EXPECT_GT(one.windows[w].iterations, plain.windows[w].iterations);
  }
  EXPECT_GT(improved, 0);  // 5 iterations per start leave room on the corners
  EXPECT_LT(one.windows_rmse_crosstrack_m, plain.windows_rmse_crosstrack_m);
  o.threads = 3;
  const FloorResult three = BestOpenLoopCrosstrack(ref, IdealProfile().plant, Nominal(), o, starts);
  EXPECT_EQ(one.rmse_crosstrack_m, three.rmse_crosstrack_m);
  EXPECT_EQ(one.steer_commands_rad, three.steer_commands_rad);
  ASSERT_EQ(one.windows.size(), three.windows.size());
  for (size_t w = 0; w < one.windows.size(); ++w) {
    EXPECT_EQ(one.windows[w].best_start, three.windows[w].best_start);
    EXPECT_EQ(one.windows[w].iterations, three.windows[w].iterations);
    EXPECT_EQ(one.windows[w].sum_sq_by_start, three.windows[w].sum_sq_by_start);
    ASSERT_EQ(one.windows[w].sum_sq_by_start.size(), 3u);
  }
}

TEST(TrackingFloor, BadInputThrows) {
  const ReferenceTrajectory ref = MakeCircle(1.1, 0.01, 3.0);
  FloorOptions o;
  o.sim_rate_hz = 45.0;  // not a multiple of 30 Hz
  EXPECT_THROW(BestOpenLoopCrosstrack(ref, IdealProfile().plant, Nominal(), o),
               std::invalid_argument);
  o = FloorOptions{};
  o.max_iterations = 0;
  EXPECT_THROW(BestOpenLoopCrosstrack(ref, IdealProfile().plant, Nominal(), o),
               std::invalid_argument);
  o = FloorOptions{};
  o.threads = 0;
  EXPECT_THROW(BestOpenLoopCrosstrack(ref, IdealProfile().plant, Nominal(), o),
               std::invalid_argument);
  o = FloorOptions{};
  o.restarts = -1;
  EXPECT_THROW(BestOpenLoopCrosstrack(ref, IdealProfile().plant, Nominal(), o),
               std::invalid_argument);
  o = FloorOptions{};
  o.restart_sigma_rad = std::nan("");
  EXPECT_THROW(BestOpenLoopCrosstrack(ref, IdealProfile().plant, Nominal(), o),
               std::invalid_argument);
  EXPECT_THROW(BestOpenLoopCrosstrack(ReferenceTrajectory(), IdealProfile().plant, Nominal(),
                                      FloorOptions{}),
               std::invalid_argument);
}

}  // namespace
}  // namespace strnav::vehicle
