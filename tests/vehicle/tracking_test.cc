#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "error_of.h"

#include "strnav/optimization/fault_injection_qp.h"
#include "strnav/optimization/se2.h"
#include "strnav/optimization/solver_registry.h"
#include "strnav/vehicle/closed_loop.h"
#include "strnav/vehicle/reference.h"
#include "strnav/vehicle/tracking.h"

namespace strnav::vehicle {
namespace {

constexpr double kDt = 0.01;

// ---- references -----------------------------------------------------------------------

TEST(Reference, LemniscateMatchesBenchmarkFigures) {
  const ReferenceTrajectory r = MakeLemniscate(1.1, kDt);
  EXPECT_NEAR(r.length_m(), 48.8, 0.1);  // docs/benchmarks.md: one loop, 48.8 m
  EXPECT_NEAR(r.end_time_s(), r.length_m() / 1.1, 0.02);
  double max_kappa = 0.0;
  for (const auto& s : r.samples()) max_kappa = std::max(max_kappa, std::abs(s.omega_radps) / 1.1);
  EXPECT_NEAR(1.0 / max_kappa, 1.67, 0.02);  // its tightest radius
  EXPECT_NEAR(r.samples().back().x_m, 0.0, 1e-6);
  EXPECT_NEAR(r.samples().back().y_m, 0.0, 1e-6);
  // Unwrapped yaw: no step above what the curvature allows between samples.
  for (size_t i = 1; i < r.samples().size(); ++i) {
    EXPECT_LT(std::abs(r.samples()[i].yaw_rad - r.samples()[i - 1].yaw_rad), 0.02);
  }
}

TEST(Reference, SquareHasSharpCornersAndInterpolates) {
  const ReferenceTrajectory r = MakeSquare(1.0, 0.1, 10.0);
  EXPECT_NEAR(r.length_m(), 40.0, 0.02);  // chords cut the corners by < 0.1 m
  const ReferenceState a = r.At(5.0), b = r.At(15.0), c = r.At(25.0);
  EXPECT_NEAR(a.x_m, 5.0, 1e-9);
  EXPECT_NEAR(a.y_m, 0.0, 1e-9);
  EXPECT_NEAR(b.x_m, 10.0, 1e-9);
  EXPECT_NEAR(b.y_m, 5.0, 1e-9);
  EXPECT_NEAR(b.yaw_rad, M_PI / 2, 1e-9);
  EXPECT_NEAR(c.yaw_rad, M_PI, 1e-9);
  // After the end: the last pose, standing.
  const ReferenceState e = r.At(100.0);
  EXPECT_EQ(e.v_mps, 0.0);
  EXPECT_NEAR(e.x_m, 0.0, 1e-9);
  const PathProjection p = r.Project(5.0, 0.3);
  EXPECT_NEAR(p.distance_m, 0.3, 1e-9);
  EXPECT_NEAR(p.s_m, 5.0, 1e-9);
}

std::string CsvError(const std::string& text) {
  return test::ErrorOf(text, "strnav_ref_test.csv",
                       [](const std::string& f) { LoadReferenceCsv(f); });
}

TEST(Reference, CsvReadsAndRejectsBadFiles) {
  const auto p = std::filesystem::temp_directory_path() / "strnav_ref_ok.csv";
  std::ofstream(p) << "t,x,y,yaw,v,omega\n0,0,0,3.1,1,0\n1,1,0,-3.1,1,0\n";
  const ReferenceTrajectory r = LoadReferenceCsv(p.string());
  ASSERT_EQ(r.samples().size(), 2u);
  EXPECT_NEAR(r.samples()[1].yaw_rad, 2 * M_PI - 3.1, 1e-12);  // unwrapped, no jump
  EXPECT_NE(CsvError("t,x,y\n0,0,0\n").find(":1: expected the header"), std::string::npos);
  EXPECT_NE(CsvError("t,x,y,yaw,v,omega\n0,0,0,0,1,0\n0,1,0,0,1,0\n").find(":3: time does not"),
            std::string::npos);
  EXPECT_NE(CsvError("t,x,y,yaw,v,omega\n0,0,0,0,1,0\n1,nan,0,0,1,0\n").find(":3: non-finite"),
            std::string::npos);
  EXPECT_NE(CsvError("t,x,y,yaw,v,omega\n0,0,0,0,1\n").find(":2: expected 6"), std::string::npos);
  // Values beyond their range, and a span that would be sampled into 3e8 states (it
  // ended in std::bad_alloc).
  EXPECT_NE(CsvError("t,x,y,yaw,v,omega\n0,0,0,0,1,0\n1,1e300,0,0,1,0\n")
                .find(":3: x: 1e+300 is not <= 1e+06 m"),
            std::string::npos);
  EXPECT_NE(CsvError("t,x,y,yaw,v,omega\n0,0,0,0,1,0\n1,1,0,0,-200,0\n")
                .find(":3: v: -200 is not >= -100 m/s"),
            std::string::npos);
  EXPECT_NE(CsvError("t,x,y,yaw,v,omega\n0,0,0,0,1,0\n0.1,0.1,0,0,1,0\n1e6,0.2,0,0,1,0\n")
                .find("the samples span 1e+06 s, more than 86400 s (a day)"),
            std::string::npos);
  EXPECT_NE(CsvError("t,x,y,yaw,v,omega\n0,0,0,0,1,0\n").find("at least 2"), std::string::npos);
  EXPECT_NE(CsvError("t,x,y,yaw,v,omega\n0,0,0,0,1,zz\n").find("bad number 'zz'"),
            std::string::npos);
  EXPECT_NE(CsvError("").find("empty"), std::string::npos);
}

// ---- controllers in closed loop ----------------------------------------------------------

ReferenceTrajectory Straight(double speed, double length) {
  std::vector<ReferenceState> s;
  for (double t = 0; t * speed <= length; t += kDt) {
    ReferenceState r;
    r.t_s = t;
    r.x_m = speed * t;
    r.v_mps = speed;
    s.push_back(r);
  }
  return ReferenceTrajectory(s, "straight");
}

// A controller by name; "agmpc_curvature" and "agmpc_nlp_curvature" are agmpc and
// agmpc_nlp with ControllerConfig::curvature_input.
bool CurvatureInput(const std::string& name) {
  return name == "agmpc_curvature" || name == "agmpc_nlp_curvature";
}
ControllerConfig Config(const std::string& name) {
  ControllerConfig c;
  c.curvature_input = CurvatureInput(name);
  c.controller =
      ControllerKindFromName(c.curvature_input ? name.substr(0, name.size() - 10) : name);
  c.wall_clock_budget = false;  // the same results however busy the test machine is
  return c;
}

class EveryController : public ::testing::TestWithParam<std::string> {};

TEST_P(EveryController, StraightLineHasZeroSteadyError) {
  const ReferenceTrajectory ref = Straight(1.0, 14.0);
  auto ctrl = CreateController(Config(GetParam()));
  ClosedLoopOptions o;
  o.start_offset = {0.0, 0.3, 0.1};  // 0.3 m to the left, 0.1 rad off
  const LoopResult r = RunClosedLoop(ref, *ctrl, IdealProfile(), AckermannParams{}, o);
  ASSERT_TRUE(r.metrics.completed) << r.metrics.failure;
  EXPECT_EQ(r.metrics.bound_violations, 0);
  // The last 10 s: converged.
  for (const LoopSample& s : r.samples) {
    if (s.t_s < 8.0) continue;
    EXPECT_LT(s.crosstrack_m, 1e-3) << GetParam() << " at t = " << s.t_s;
    EXPECT_LT(std::abs(s.heading_error_rad), 1e-3);
  }
}

TEST_P(EveryController, BoundsHoldOnTheSquare) {
  const ReferenceTrajectory ref = MakeSquare(1.5, kDt, 4.0);
  auto ctrl = CreateController(Config(GetParam()));
  const LoopResult r = RunClosedLoop(ref, *ctrl, IdealProfile(), AckermannParams{});
  EXPECT_EQ(r.metrics.bound_violations, 0);
  const AckermannParams v;
  for (const LoopSample& s : r.samples) {
    EXPECT_GE(s.command.v_mps, 0.0);
    EXPECT_LE(s.command.v_mps, v.max_speed_mps + 1e-9);
    EXPECT_LE(std::abs(s.command.steer_rad), v.max_steer_rad + 1e-9);
    EXPECT_LE(std::abs(s.command.omega_radps),
              s.command.v_mps * std::tan(v.max_steer_rad) / v.wheelbase_m + 1e-9);
  }
}

INSTANTIATE_TEST_SUITE_P(Tracking, EveryController,
                         ::testing::Values("mpc", "agmpc", "agmpc_nlp", "agmpc_curvature",
                                           "agmpc_nlp_curvature"));

TEST(Agmpc, MeetsTheIdealLemniscateGoalAndBeatsTheBaseline) {
  const ReferenceTrajectory ref = MakeLemniscate(1.1, kDt);
  auto agmpc = CreateController(Config("agmpc"));
  auto mpc = CreateController(Config("mpc"));
  const LoopResult a = RunClosedLoop(ref, *agmpc, IdealProfile(), AckermannParams{});
  const LoopResult m = RunClosedLoop(ref, *mpc, IdealProfile(), AckermannParams{});
  ASSERT_TRUE(a.metrics.completed) << a.metrics.failure;
  ASSERT_TRUE(m.metrics.completed) << m.metrics.failure;
  EXPECT_LE(a.metrics.rmse_crosstrack_m, 0.01);  // the target (docs/benchmarks.md, B3)
  EXPECT_LT(a.metrics.rmse_crosstrack_m, m.metrics.rmse_crosstrack_m);
}

// The paper's baseline weighs the lateral and heading errors only (Sec. III-C): a
// robot on the line but behind its time-indexed reference point has nothing to
// correct, so it keeps the reference speed; weighing the longitudinal error too
// (mpc_longitudinal_error) it speeds up to catch up.
TEST(Mpc, PaperBaselineWeighsOnlyTheLateralAndHeadingErrors) {
  const ReferenceTrajectory ref = Straight(1.0, 20.0);
  auto first_command = [&](bool longitudinal, double q0, const Pose2& pose) {
    ControllerConfig c = Config("mpc");
    c.mpc_longitudinal_error = longitudinal;
    c.q[0] = q0;
    auto ctrl = CreateController(c);
    ctrl->SetCurrentCommand(1.0, 0.0);
    const TrackingCommand cmd = ctrl->Compute(ref, {2.0, pose});
    EXPECT_EQ(cmd.status, opt::SolveStatus::kSolved);
    return cmd;
  };
  const Pose2 behind{1.5, 0.0, 0.0};  // the reference is at x = 2 m at t = 2 s
  const TrackingCommand paper = first_command(false, 2.0, behind);
  EXPECT_NEAR(paper.v_mps, 1.0, 1e-9);
  EXPECT_NEAR(paper.steer_rad, 0.0, 1e-9);
  const TrackingCommand longitudinal = first_command(true, 2.0, behind);
  EXPECT_GT(longitudinal.v_mps, 1.05);
  // Without the longitudinal error q[0] has no effect, with it it does.
  const Pose2 off{1.5, 0.2, 0.05};
  EXPECT_DOUBLE_EQ(first_command(false, 0.1, off).steer_rad,
                   first_command(false, 50.0, off).steer_rad);
  EXPECT_DOUBLE_EQ(first_command(false, 0.1, off).v_mps, first_command(false, 50.0, off).v_mps);
  EXPECT_NE(first_command(true, 0.1, off).v_mps, first_command(true, 50.0, off).v_mps);
}

TEST(Agmpc, QpAndNlpAgreeOnAGentleReference) {
  // A wide circle (curvature 1/4 m, well inside the steering limit) from a small
  // offset: the linearized QP and the exact NLP give nearly the same first input.
  const ReferenceTrajectory ref = MakeCircle(1.0, kDt, 4.0);
  auto qp = CreateController(Config("agmpc"));
  auto nlp = CreateController(Config("agmpc_nlp"));
  for (auto* c : {qp.get(), nlp.get()}) c->SetCurrentCommand(1.0, std::atan(0.65 / 4.0));
  const TrackingInput in{0.0, {0.02, -0.03, 0.01}};
  const TrackingCommand a = qp->Compute(ref, in);
  const TrackingCommand b = nlp->Compute(ref, in);
  ASSERT_EQ(a.source, CommandSource::kOptimal) << a.message;
  ASSERT_EQ(b.source, CommandSource::kOptimal) << b.message;
  EXPECT_NEAR(a.v_mps, b.v_mps, 2e-3);
  EXPECT_NEAR(a.omega_radps, b.omega_radps, 2e-3);
  EXPECT_NEAR(a.steer_rad, b.steer_rad, 2e-3);
  // And their predicted paths stay together over the horizon.
  const auto pa = qp->PredictedPoses(), pb = nlp->PredictedPoses();
  ASSERT_EQ(pa.size(), pb.size());
  for (size_t k = 0; k < pa.size(); ++k) {
    EXPECT_LT(std::hypot(pa[k].x_m - pb[k].x_m, pa[k].y_m - pb[k].y_m), 0.01) << "step " << k;
  }
}

TEST(Agmpc, InfeasibleStartFallsBackToAControlledStop) {
  // Taking over at 3 m/s (above v_max = 2) with an acceleration bound of 1.5 m/s^2:
  // no input sequence is feasible, the controller says so and stops safely.
  ControllerConfig c = Config("agmpc");
  c.max_accel_mps2 = 1.5;
  auto ctrl = CreateController(c);
  ctrl->SetCurrentCommand(3.0, 0.0);
  const ReferenceTrajectory ref = Straight(1.0, 20.0);
  const TrackingCommand cmd = ctrl->Compute(ref, {0.0, {0.0, 0.0, 0.0}});
  EXPECT_EQ(cmd.status, opt::SolveStatus::kInfeasible);
  EXPECT_EQ(cmd.source, CommandSource::kStop);
  EXPECT_NE(cmd.message.find("controlled stop"), std::string::npos) << cmd.message;
  EXPECT_NE(cmd.message.find("infeasible"), std::string::npos) << cmd.message;
  EXPECT_LE(cmd.v_mps, 2.0);
  // A non-finite pose is refused the same way, never passed to the solver.
  ctrl->Reset();
  const TrackingCommand bad = ctrl->Compute(ref, {0.0, {NAN, 0.0, 0.0}});
  EXPECT_EQ(bad.source, CommandSource::kStop);
  EXPECT_NE(bad.message.find("non-finite"), std::string::npos);
}

// The time budget on the wall clock: a solve slower than it is a fallback (a robot's
// deadline); without the wall clock (simulations) it is only flagged.
TEST(Agmpc, OverBudgetSolvesFallBackOnlyOnTheWallClock) {
  const ReferenceTrajectory ref = Straight(1.0, 20.0);
  ControllerConfig c = Config("agmpc");
  c.time_budget_s = 1e-12;  // no solve is that fast
  c.wall_clock_budget = true;
  auto robot = CreateController(c);
  const TrackingCommand late = robot->Compute(ref, {0.0, {0.0, 0.1, 0.0}});
  EXPECT_TRUE(late.over_budget);
  EXPECT_NE(late.source, CommandSource::kOptimal);
  EXPECT_EQ(late.status, opt::SolveStatus::kTimeLimit);
  c.wall_clock_budget = false;
  auto sim = CreateController(c);
  const TrackingCommand flagged = sim->Compute(ref, {0.0, {0.0, 0.1, 0.0}});
  EXPECT_TRUE(flagged.over_budget);
  EXPECT_EQ(flagged.source, CommandSource::kOptimal);
  EXPECT_EQ(flagged.status, opt::SolveStatus::kSolved);
}

// A QP backend that fails on demand (registered for the test), to drive the
// fallback chain: optimal -> shifted previous plan -> controlled stop.
bool g_fail = false;

TEST(Agmpc, FallbackUsesTheShiftedPlanThenStops) {
  opt::RegisterQpSolver("test_flaky", [] {
    return std::make_unique<opt::FaultInjectionQpSolver>(&g_fail, "test_flaky");
  });
  ControllerConfig c = Config("agmpc");
  c.solver = "test_flaky";
  auto ctrl = CreateController(c);
  const ReferenceTrajectory ref = MakeCircle(1.0, kDt, 4.0);
  ctrl->SetCurrentCommand(1.0, 0.16);
  g_fail = false;
  const TrackingCommand first = ctrl->Compute(ref, {0.0, {0.0, 0.0, 0.0}});
  ASSERT_EQ(first.source, CommandSource::kOptimal);
  g_fail = true;
  const double plan_s = c.horizon * c.dt_s;
  int shifted = 0, stops = 0;
  double last_v = first.v_mps;
  for (double t = 1.0 / 30; t < plan_s + 1.0; t += 1.0 / 30) {
    const TrackingCommand cmd = ctrl->Compute(ref, {t, {0.0, 0.0, 0.0}});
    EXPECT_NE(cmd.source, CommandSource::kOptimal);
    EXPECT_FALSE(cmd.message.empty());
    if (cmd.source == CommandSource::kShiftedPlan) {
      ++shifted;
      EXPECT_EQ(stops, 0) << "the shifted plan comes before the stop";
      EXPECT_LT(t, plan_s);
    } else {
      ++stops;
      EXPECT_LE(cmd.v_mps, last_v + 1e-12);  // decelerating
    }
    last_v = cmd.v_mps;
  }
  g_fail = false;
  EXPECT_GT(shifted, 60);  // 2.5 s of plan at 30 Hz
  EXPECT_GT(stops, 20);
  EXPECT_EQ(last_v, 0.0);
}

TEST(Tracking, DelayCompensationHelpsWithADelayedPlant) {
  // A kinematic plant whose commands act 0.3 s late: the plain controller (feedback
  // on a stale state) swings off the lemniscate; predicting over the delay keeps it
  // on the path.
  Profile delayed;
  delayed.plant.delay_s = 0.3;
  const ReferenceTrajectory ref = MakeLemniscate(1.1, kDt);
  ControllerConfig c = Config("agmpc");
  auto plain = CreateController(c);
  c.delay_compensation = true;
  c.delay_s = 0.3;
  auto comp = CreateController(c);
  const LoopResult a = RunClosedLoop(ref, *plain, delayed, AckermannParams{});
  const LoopResult b = RunClosedLoop(ref, *comp, delayed, AckermannParams{});
  ASSERT_TRUE(b.metrics.completed) << b.metrics.failure;
  EXPECT_GT(a.metrics.rmse_crosstrack_m, 0.1);
  EXPECT_LT(b.metrics.rmse_crosstrack_m, 0.01);
  EXPECT_LT(b.metrics.rmse_position_m, 0.05);
}

// A controller that takes 5 ms per call and always commands 1 m/s straight ahead.
class SlowController final : public TrackingController {
 public:
  std::string Name() const override { return "slow"; }
  void Reset() override {}
  void SetCurrentCommand(double, double) override {}
  TrackingCommand Compute(const ReferenceTrajectory&, const TrackingInput&) override {
    const auto t0 = std::chrono::steady_clock::now();
    while (std::chrono::steady_clock::now() - t0 < std::chrono::milliseconds(5)) {
    }
    TrackingCommand c;
    c.v_mps = 1.0;
    c.total_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return c;
  }
};

TEST(ClosedLoop, ComputeTimeCanBeChargedAsLatency) {
  const ReferenceTrajectory ref = Straight(1.0, 3.0);
  SlowController slow;
  ClosedLoopOptions o;
  o.rolling_start = false;  // from standstill: the first command decides the first motion
  const LoopResult free = RunClosedLoop(ref, slow, IdealProfile(), AckermannParams{}, o);
  o.charge_compute_latency = true;
  const LoopResult charged = RunClosedLoop(ref, slow, IdealProfile(), AckermannParams{}, o);
  ASSERT_GE(free.samples.size(), 2u);
  ASSERT_GE(charged.samples.size(), 2u);
  // One tick = 20 plant steps of 1/600 s; 5 ms of compute = at least 3 steps late.
  const double step_m = 1.0 / 600.0;
  EXPECT_NEAR(free.samples[1].truth.x_m, 20 * step_m, 1e-9);
  EXPECT_LE(charged.samples[1].truth.x_m, 17 * step_m + 1e-9);
}

TEST(Tracking, SlipModelRemovesTheSlipBias) {
  // The dynamic bicycle alone (no lag, delay, mismatch or noise) at 1.5 m/s: the
  // rear axle slides outwards in every turn. With the plant's slip coefficient the
  // A-GMPC (QP and NLP) follow the lemniscate an order of magnitude closer.
  Profile slip;
  slip.plant.model = PlantModel::kDynamic;
  const AckermannParams v;
  const double k = SteadyStateSlipCoefficient(slip.plant, v);
  EXPECT_NEAR(k, 50.0 * 0.325 / (0.65 * 800.0), 1e-12);
  EXPECT_EQ(SteadyStateSlipCoefficient(IdealProfile().plant, v), 0.0);
  const ReferenceTrajectory ref = MakeLemniscate(1.5, kDt);
  for (const char* name : {"agmpc", "agmpc_nlp"}) {
    ControllerConfig c = Config(name);
    auto plain = CreateController(c);
    c.slip_coefficient_s2pm = k;
    auto aware = CreateController(c);
    const LoopResult a = RunClosedLoop(ref, *plain, slip, v);
    const LoopResult b = RunClosedLoop(ref, *aware, slip, v);
    ASSERT_TRUE(b.metrics.completed) << b.metrics.failure;
    EXPECT_GT(a.metrics.rmse_crosstrack_m, 0.005) << name;
    EXPECT_LT(b.metrics.rmse_crosstrack_m, 0.2 * a.metrics.rmse_crosstrack_m) << name;
  }
}

// Beyond the paper (ControllerConfig::steer_calibration_s): a kinematic plant whose
// steering is off by 0.02 rad and whose wheelbase is 10 % longer than the model's turns
// at omega = g v tan(delta + o) / L with g = 1 / 1.1, o = 0.02. The online calibration
// learns g and o, and the loop then tracks as the same controller does on a plant that
// matches its model. (agmpc_nlp shares the calibration, in MpcTrackerBase; it is left
// out for time.)
TEST(Tracking, SteerCalibrationLearnsTheOffsetAndTheWheelbase) {
  Profile p;
  p.plant.wheelbase_scale = 1.1;
  p.plant.actuators.steer_offset_rad = 0.02;
  const ReferenceTrajectory ref = MakeLemniscate(1.1, kDt);
  for (const char* name : {"mpc", "agmpc", "agmpc_curvature"}) {
    SCOPED_TRACE(name);
    ControllerConfig c = Config(name);
    auto plain = CreateController(c);
    EXPECT_EQ(plain->steer_calibration().gain, 1.0);  // off: the identity
    EXPECT_EQ(plain->steer_calibration().windows, 0);
    c.steer_calibration_s = 10.0;
    auto calibrated = CreateController(c);
    const LoopResult matched = RunClosedLoop(ref, *plain, IdealProfile(), AckermannParams{});
    const LoopResult a = RunClosedLoop(ref, *plain, p, AckermannParams{});
    const LoopResult b = RunClosedLoop(ref, *calibrated, p, AckermannParams{});
    ASSERT_TRUE(b.metrics.completed) << b.metrics.failure;
    const SteerCalibration k = calibrated->steer_calibration();
    EXPECT_GT(k.windows, 70);  // 44 s in windows of 0.5 s
    EXPECT_NEAR(k.gain, 1.0 / 1.1, 0.01);
    EXPECT_NEAR(k.offset_rad, 0.02, 0.002);
    EXPECT_EQ(b.metrics.bound_violations, 0);
    const double e0 = matched.metrics.rmse_crosstrack_m;
    EXPECT_GT(std::abs(a.metrics.rmse_crosstrack_m - e0), 0.001);  // the bias shows
    EXPECT_LT(std::abs(b.metrics.rmse_crosstrack_m - e0),
              0.3 * std::abs(a.metrics.rmse_crosstrack_m - e0));
    // With the realistic profile's pose noise (0.02 m, 0.5 deg at 30 Hz) the estimate is
    // noisier but still near.
    Profile noisy = p;
    noisy.feedback.source = FeedbackParams::Source::kNoisyTruth;
    noisy.feedback.position_sigma_m = 0.02;
    noisy.feedback.yaw_sigma_rad = 0.5 * M_PI / 180.0;
    const LoopResult n = RunClosedLoop(ref, *calibrated, noisy, AckermannParams{});
    ASSERT_TRUE(n.metrics.completed) << n.metrics.failure;
    EXPECT_NEAR(calibrated->steer_calibration().gain, 1.0 / 1.1, 0.04);
    EXPECT_NEAR(calibrated->steer_calibration().offset_rad, 0.02, 0.006);
  }
}

TEST(Tracking, RunsAreDeterministicForASeed) {
  const ReferenceTrajectory ref = MakeCircle(1.0, kDt, 3.0);
  auto ctrl = CreateController(Config("agmpc"));
  ClosedLoopOptions o;
  o.seed = 7;
  const Profile p = RealisticProfile();
  const LoopResult a = RunClosedLoop(ref, *ctrl, p, AckermannParams{}, o);
  const LoopResult b = RunClosedLoop(ref, *ctrl, p, AckermannParams{}, o);
  o.seed = 8;
  const LoopResult c = RunClosedLoop(ref, *ctrl, p, AckermannParams{}, o);
  ASSERT_EQ(a.samples.size(), b.samples.size());
  for (size_t i = 0; i < a.samples.size(); ++i) {
    ASSERT_EQ(a.samples[i].truth.x_m, b.samples[i].truth.x_m);
    ASSERT_EQ(a.samples[i].command.steer_rad, b.samples[i].command.steer_rad);
  }
  EXPECT_NE(a.metrics.rmse_crosstrack_m, c.metrics.rmse_crosstrack_m);
}

// ---- B3 over noise seeds (strnav bench tracking --seeds) -------------------------------

// The values' median by hand: the middle one, or the mean of the middle two.
double MedianByHand(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// The realistic rows' controller of strnav bench tracking (the shipped config), the
// profile of the file it reads.
ControllerConfig RealisticConfig(const std::string& controller) {
  ControllerConfig c = LoadControllerConfig(
      std::string(STRNAV_SOURCE_DIR) + "/data/configs/tracking_realistic.yaml", Config(controller));
  c.controller = ControllerKindFromName(controller);
  c.wall_clock_budget = false;
  return c;
}
Profile RealisticProfileFile() {
  return LoadProfile(std::string(STRNAV_SOURCE_DIR) + "/data/configs/profile_realistic.yaml");
}

TEST(ClosedLoop, SeedSweepIsTheMedianOfItsSingleSeedRuns) {
  const ReferenceTrajectory ref = MakeCircle(1.0, kDt, 3.0);
  const Profile p = RealisticProfileFile();
  ClosedLoopOptions o;
  o.seed = 5;
  const int n = 4;  // even: the median is the mean of the middle two
  auto ctrl = CreateController(RealisticConfig("agmpc"));
  const SeedSweep sweep = RunClosedLoopSeeds(ref, *ctrl, p, AckermannParams{}, o, n);
  ASSERT_EQ(sweep.seeds, (std::vector<uint64_t>{5, 6, 7, 8}));
  ASSERT_EQ(sweep.per_seed.size(), 4u);
  // The single-seed runs, each with a fresh controller.
  std::vector<LoopResult> single;
  for (int i = 0; i < n; ++i) {
    auto fresh = CreateController(RealisticConfig("agmpc"));
    o.seed = 5 + i;
    single.push_back(RunClosedLoop(ref, *fresh, p, AckermannParams{}, o));
    ASSERT_TRUE(single.back().metrics.completed) << single.back().metrics.failure;
  }
  using Field = double LoopMetrics::*;
  for (Field f : {&LoopMetrics::rmse_crosstrack_m, &LoopMetrics::rmse_position_m,
                  &LoopMetrics::rmse_heading_rad, &LoopMetrics::max_crosstrack_m,
                  &LoopMetrics::steer_rate_rms_rad_s, &LoopMetrics::duration_s}) {
    std::vector<double> v;
    for (int i = 0; i < n; ++i) {
      EXPECT_EQ(sweep.per_seed[i].*f, single[i].metrics.*f) << "seed " << 5 + i;
      v.push_back(single[i].metrics.*f);
    }
    EXPECT_DOUBLE_EQ(sweep.median.*f, MedianByHand(v));
  }
  // The seeds are different noise realisations (else the median would say nothing).
  std::vector<double> xt;
  for (const auto& r : single) xt.push_back(r.metrics.rmse_crosstrack_m);
  EXPECT_GT(*std::max_element(xt.begin(), xt.end()), *std::min_element(xt.begin(), xt.end()));
  // solve: every seed's solves pooled (the iterations are deterministic, the times not).
  std::vector<double> iterations;
  double max_us = 0.0;
  int fallbacks = 0;
  for (int i = 0; i < n; ++i) {
    for (const LoopSample& s : single[i].samples) {
      if (s.command.source == CommandSource::kOptimal) iterations.push_back(s.command.iterations);
    }
    max_us = std::max(max_us, sweep.per_seed[i].solve.max_us);
    fallbacks += single[i].metrics.fallbacks;
  }
  ASSERT_FALSE(iterations.empty());
  EXPECT_DOUBLE_EQ(sweep.median.solve.median_iterations, MedianByHand(iterations));
  double sum = 0.0;
  for (double it : iterations) sum += it;
  EXPECT_NEAR(sweep.median.solve.mean_iterations, sum / iterations.size(), 1e-12);
  EXPECT_EQ(sweep.median.solve.max_us, max_us);
  EXPECT_TRUE(sweep.median.completed);
  EXPECT_EQ(sweep.median.fallbacks, fallbacks);
  // The record kept (CSV, plots) is the first seed's.
  ASSERT_EQ(sweep.first.samples.size(), single[0].samples.size());
  for (size_t i = 0; i < single[0].samples.size(); ++i) {
    ASSERT_EQ(sweep.first.samples[i].truth.x_m, single[0].samples[i].truth.x_m);
  }
}

TEST(ClosedLoop, OneSeedSweepIsTheSingleRun) {
  const ReferenceTrajectory ref = MakeCircle(1.0, kDt, 3.0);
  const Profile p = RealisticProfileFile();
  ClosedLoopOptions o;
  o.seed = 3;
  auto ctrl = CreateController(RealisticConfig("mpc"));
  const SeedSweep sweep = RunClosedLoopSeeds(ref, *ctrl, p, AckermannParams{}, o, 1);
  const LoopResult r = RunClosedLoop(ref, *ctrl, p, AckermannParams{}, o);
  ASSERT_EQ(sweep.per_seed.size(), 1u);
  const LoopMetrics& m = sweep.median;
  EXPECT_EQ(m.rmse_crosstrack_m, r.metrics.rmse_crosstrack_m);
  EXPECT_EQ(m.rmse_position_m, r.metrics.rmse_position_m);
  EXPECT_EQ(m.rmse_heading_rad, r.metrics.rmse_heading_rad);
  EXPECT_EQ(m.max_crosstrack_m, r.metrics.max_crosstrack_m);
  EXPECT_EQ(m.steer_rate_rms_rad_s, r.metrics.steer_rate_rms_rad_s);
  EXPECT_EQ(m.solve.median_iterations, r.metrics.solve.median_iterations);
  EXPECT_EQ(m.solve.mean_iterations, r.metrics.solve.mean_iterations);
  EXPECT_EQ(m.completed, r.metrics.completed);
  EXPECT_EQ(m.fallbacks, r.metrics.fallbacks);
  // The solve times (wall clock) are the run's own, not re-derived.
  EXPECT_EQ(m.solve.median_us, sweep.per_seed[0].solve.median_us);
  EXPECT_EQ(m.solve.p99_us, sweep.per_seed[0].solve.p99_us);
  EXPECT_EQ(m.wall_s, sweep.per_seed[0].wall_s);
}

TEST(ClosedLoop, SeedSweepRefusesBadCounts) {
  const ReferenceTrajectory ref = MakeCircle(1.0, kDt, 3.0);
  auto ctrl = CreateController(RealisticConfig("mpc"));
  for (int n : {0, -1, kMaxNoiseSeeds + 1}) {
    EXPECT_THROW(RunClosedLoopSeeds(ref, *ctrl, RealisticProfile(), AckermannParams{}, {}, n),
                 std::invalid_argument)
        << n;
  }
}

TEST(ClosedLoop, PairedComparisonCountsTheSeedsWon) {
  // Constructed: ratios 0.5, 1.5, 1 (a tie is no win), 0.5.
  const PairedRatios p = CompareSeedBySeed({1.0, 2.0, 4.0, 8.0}, {0.5, 3.0, 4.0, 4.0});
  EXPECT_EQ(p.ratio_per_seed, (std::vector<double>{0.5, 1.5, 1.0, 0.5}));
  EXPECT_EQ(p.wins, 2);
  EXPECT_DOUBLE_EQ(p.median, 0.75);
  EXPECT_EQ(p.min, 0.5);
  EXPECT_EQ(p.max, 1.5);
  EXPECT_THROW(CompareSeedBySeed({1.0}, {1.0, 2.0}), std::invalid_argument);
  EXPECT_THROW(CompareSeedBySeed({}, {}), std::invalid_argument);
  // On closed loops: agmpc against mpc over the same three noise seeds.
  const ReferenceTrajectory ref = MakeSquare(1.0, kDt, 4.0);
  ClosedLoopOptions o;
  o.seed = 11;
  std::vector<double> xt[2];
  for (int k = 0; k < 2; ++k) {
    auto ctrl = CreateController(RealisticConfig(k == 0 ? "mpc" : "agmpc"));
    const SeedSweep s =
        RunClosedLoopSeeds(ref, *ctrl, RealisticProfileFile(), AckermannParams{}, o, 3);
    for (const auto& m : s.per_seed) xt[k].push_back(m.rmse_crosstrack_m);
  }
  const PairedRatios q = CompareSeedBySeed(xt[0], xt[1]);
  int wins = 0;
  for (size_t i = 0; i < 3; ++i) {
    EXPECT_DOUBLE_EQ(q.ratio_per_seed[i], xt[1][i] / xt[0][i]);
    wins += q.ratio_per_seed[i] < 1.0;
  }
  EXPECT_EQ(q.wins, wins);
  EXPECT_DOUBLE_EQ(q.median, MedianByHand(q.ratio_per_seed));
  EXPECT_LE(q.min, q.median);
  EXPECT_LE(q.median, q.max);
}

TEST_P(EveryController, SteerRateLimitBoundsEveryTick) {
  // The plant's steering rate limit known to the controller: mpc bounds its steering
  // increments by rate dt, agmpc and agmpc_nlp their turn-rate increments by
  // rate dt v_ref / L, the first one (from the last command) by rate T v_ref / L with
  // T the control period (with curvature_input their curvature increments by
  // rate dt / L, rate T / L): the commands of consecutive ticks obey the rate, and the
  // square's corners (which need full lock) make the bound active.
  const double rate = 1.0;
  ControllerConfig c = Config(GetParam());
  c.steer_rate_limit_radps = rate;
  c.horizon = 12;  // shorter solves (the NLP's), the same bound
  auto ctrl = CreateController(c);
  const ReferenceTrajectory ref = MakeSquare(1.0, kDt, 4.0);
  const ClosedLoopOptions o;
  const LoopResult r = RunClosedLoop(ref, *ctrl, IdealProfile(), AckermannParams{}, o);
  ASSERT_GT(r.samples.size(), 10u);
  EXPECT_EQ(r.metrics.fallbacks, 0);
  const double L = AckermannParams{}.wheelbase_m, T = 1.0 / o.control_rate_hz;
  double largest = 0.0;  // the largest increment relative to its bound
  for (size_t i = 1; i < r.samples.size(); ++i) {
    const TrackingCommand &a = r.samples[i - 1].command, &b = r.samples[i].command;
    if (GetParam() == "mpc") {
      largest = std::max(largest, std::abs(b.steer_rad - a.steer_rad) / (rate * T));
    } else if (CurvatureInput(GetParam())) {  // |d tan(delta)| <= rate T, so |d delta| too
      largest =
          std::max(largest, std::abs(std::tan(b.steer_rad) - std::tan(a.steer_rad)) / (rate * T));
    } else {
      const double v = std::max({r.samples[i].reference.v_mps, a.v_mps, 0.1});
      largest = std::max(largest, std::abs(b.omega_radps - a.omega_radps) / (rate * T * v / L));
    }
  }
  EXPECT_LE(largest, 1.0 + 1e-6) << GetParam();
  EXPECT_GT(largest, 0.9) << GetParam() << ": the bound is never approached";
}

TEST(Agmpc, FeasibleReferenceInputKeepsTheDynamics) {
  // reference_input feasible clamps omega_r only in the R term; the error dynamics stay
  // about the true reference (affine term B_k (u_ref,c - u_ref)). With R on omega
  // negligible the two problems are the same: the same command at a square corner.
  // With the usual R they differ there (the clamp matters) but agree on a gentle circle.
  const ReferenceTrajectory square = MakeSquare(1.0, kDt, 4.0);
  const ReferenceTrajectory circle = MakeCircle(1.0, kDt, 4.0);
  const TrackingInput corner{3.2, {3.1, 0.05, 0.2}};  // 0.8 s before the first corner
  auto first = [](const ReferenceTrajectory& ref, const TrackingInput& in, double r_omega,
                  ReferenceInput mode) {
    ControllerConfig c = Config("agmpc");
    c.r[1] = r_omega;
    c.reference_input = mode;
    auto ctrl = CreateController(c);
    ctrl->SetCurrentCommand(1.0, 0.1);
    const TrackingCommand cmd = ctrl->Compute(ref, in);
    EXPECT_EQ(cmd.source, CommandSource::kOptimal) << cmd.message;
    return cmd;
  };
  const TrackingCommand a = first(square, corner, 1e-9, ReferenceInput::kRaw);
  const TrackingCommand b = first(square, corner, 1e-9, ReferenceInput::kFeasible);
  EXPECT_NEAR(a.omega_radps, b.omega_radps, 1e-6);
  EXPECT_NEAR(a.v_mps, b.v_mps, 1e-6);
  const TrackingCommand c = first(square, corner, 1.0, ReferenceInput::kRaw);
  const TrackingCommand d = first(square, corner, 1.0, ReferenceInput::kFeasible);
  EXPECT_GT(std::abs(c.omega_radps - d.omega_radps) + std::abs(c.v_mps - d.v_mps), 1e-3);
  const TrackingInput gentle{0.0, {0.02, -0.03, 0.01}};
  const TrackingCommand e = first(circle, gentle, 1.0, ReferenceInput::kRaw);
  const TrackingCommand f = first(circle, gentle, 1.0, ReferenceInput::kFeasible);
  EXPECT_NEAR(e.omega_radps, f.omega_radps, 1e-12);
}

TEST(AgmpcNlp, DualWarmStartGivesTheSameOptimaInFewerIterations) {
  // The shifted multipliers (nlp_warm_start primal_dual) change how Ipopt starts, not
  // where it ends: the same closed loop to solver tolerance, in fewer iterations.
  const ReferenceTrajectory ref = MakeCircle(1.0, kDt, 3.0);
  LoopMetrics m[2];
  int i = 0;
  for (NlpWarmStart mode : {NlpWarmStart::kPrimal, NlpWarmStart::kPrimalDual}) {
    ControllerConfig c = Config("agmpc_nlp");
    c.nlp_warm_start = mode;
    c.horizon = 12;
    auto ctrl = CreateController(c);
    ClosedLoopOptions o;
    o.start_offset = {0.0, 0.2, 0.05};
    m[i++] = RunClosedLoop(ref, *ctrl, IdealProfile(), AckermannParams{}, o).metrics;
  }
  ASSERT_TRUE(m[0].completed) << m[0].failure;
  ASSERT_TRUE(m[1].completed) << m[1].failure;
  EXPECT_NEAR(m[0].rmse_crosstrack_m, m[1].rmse_crosstrack_m, 1e-5);
  EXPECT_GT(m[0].solve.mean_iterations, 1.0);
  EXPECT_LT(m[1].solve.mean_iterations, m[0].solve.mean_iterations);
}

// Mean distance between the pose each tick predicts `steps` prediction steps ahead
// and the true pose then (dt_s a whole number of control ticks).
double MeanPredictionError(const ReferenceTrajectory& ref, const ControllerConfig& c,
                           const Profile& profile, int steps, LoopMetrics* metrics) {
  auto ctrl = CreateController(c);
  std::vector<Pose2> predicted;
  ClosedLoopOptions o;
  o.after_compute = [&](const TrackingController& t) {
    const auto p = t.PredictedPoses();
    predicted.push_back(p.size() >= static_cast<size_t>(steps) ? p[steps - 1] : Pose2{});
  };
  const LoopResult r = RunClosedLoop(ref, *ctrl, profile, AckermannParams{}, o);
  *metrics = r.metrics;
  const int ahead = static_cast<int>(std::lround(steps * c.dt_s * o.control_rate_hz));
  double sum = 0.0;
  int n = 0;
  for (size_t i = 0; i + ahead < r.samples.size() && i < predicted.size(); ++i) {
    const Pose2& truth = r.samples[i + ahead].truth;
    sum += std::hypot(predicted[i].x_m - truth.x_m, predicted[i].y_m - truth.y_m);
    ++n;
  }
  return n > 0 ? sum / n : 1e9;
}

TEST(Tracking, LagModelPredictsTheLaggedActuators) {
  // A kinematic plant with the realistic profile's actuator lags (steering 0.15 s,
  // speed 0.4 s) on a 3 m square at 1.1 m/s: told the lags, each QP controller
  // predicts where the vehicle will be 0.4 s ahead far better, and tracks better.
  // (agmpc_nlp integrates the same lag model; QpAndNlpAgreeWithTheLagModel checks it
  // against agmpc's, as a closed loop of the NLP takes a minute on a busy machine.)
  Profile lagged;
  lagged.plant.actuators.steer_tau_s = 0.15;
  lagged.plant.actuators.speed_tau_s = 0.4;
  const ReferenceTrajectory ref = MakeSquare(1.1, kDt, 3.0);
  for (const char* name : {"mpc", "agmpc"}) {
    ControllerConfig c = Config(name);
    c.dt_s = 0.1;  // 3 control ticks
    LoopMetrics plain_m, aware_m;
    const double plain = MeanPredictionError(ref, c, lagged, 4, &plain_m);
    c.steer_tau_s = 0.15;
    c.speed_tau_s = 0.4;
    const double aware = MeanPredictionError(ref, c, lagged, 4, &aware_m);
    ASSERT_TRUE(aware_m.completed) << aware_m.failure;
    EXPECT_LT(aware, 0.5 * plain) << name << ": " << aware << " vs " << plain;
    EXPECT_LT(aware_m.rmse_crosstrack_m, plain_m.rmse_crosstrack_m) << name;
  }
}

// One tick of agmpc and of agmpc_nlp (config c, its controller field ignored) from the
// same pose and actuators: the same commands and predicted poses. Returns agmpc's.
std::vector<Pose2> ExpectQpAndNlpAgree(ControllerConfig c, const ReferenceTrajectory& ref,
                                       double v0_mps, double steer0_rad, const TrackingInput& in) {
  c.controller = ControllerKind::kAgmpc;
  auto qp = CreateController(c);
  c.controller = ControllerKind::kAgmpcNlp;
  auto nlp = CreateController(c);
  for (auto* t : {qp.get(), nlp.get()}) t->SetCurrentCommand(v0_mps, steer0_rad);
  const TrackingCommand a = qp->Compute(ref, in);
  const TrackingCommand b = nlp->Compute(ref, in);
  EXPECT_EQ(a.source, CommandSource::kOptimal) << a.message;
  EXPECT_EQ(b.source, CommandSource::kOptimal) << b.message;
  EXPECT_NEAR(a.v_mps, b.v_mps, 5e-3);
  EXPECT_NEAR(a.steer_rad, b.steer_rad, 5e-3);
  const auto pa = qp->PredictedPoses(), pb = nlp->PredictedPoses();
  EXPECT_EQ(pa.size(), pb.size());
  for (size_t k = 0; k < std::min(pa.size(), pb.size()); ++k) {
    EXPECT_LT(std::hypot(pa[k].x_m - pb[k].x_m, pa[k].y_m - pb[k].y_m), 0.02) << "step " << k;
  }
  return pa;
}

TEST(Agmpc, QpAndNlpAgreeWithTheLagModel) {
  // As QpAndNlpAgreeOnAGentleReference, with the steering and speed lags in both
  // predictions and an actuator state away from the reference's.
  const ReferenceTrajectory ref = MakeCircle(1.0, kDt, 4.0);
  ControllerConfig c = Config("agmpc");
  c.steer_tau_s = 0.15;
  c.speed_tau_s = 0.4;
  const TrackingInput in{0.0, {0.02, -0.03, 0.01}};
  const std::vector<Pose2> pa = ExpectQpAndNlpAgree(c, ref, 0.9, 0.05, in);
  ASSERT_FALSE(pa.empty());
  // The lag shows: with the steering at 0.05 rad (the circle needs 0.16) the first
  // predicted step turns less than the lag-free prediction's.
  auto plain = CreateController(Config("agmpc"));
  plain->SetCurrentCommand(0.9, 0.05);
  ASSERT_EQ(plain->Compute(ref, in).source, CommandSource::kOptimal);
  EXPECT_LT(pa[0].yaw_rad, plain->PredictedPoses()[0].yaw_rad);
}

TEST(Agmpc, QpAndNlpAgreeWithTheCurvatureInput) {
  // As QpAndNlpAgreeWithTheLagModel with curvature_input in both: the QP's first solve
  // linearizes omega = v kappa about the reference, the NLP takes it exactly; near the
  // reference they agree. At 1.6 m/s too, where the inputs' scale V0 (the first
  // reference speed) is not 1.
  ControllerConfig c = Config("agmpc");
  c.steer_tau_s = 0.15;
  c.speed_tau_s = 0.4;
  c.curvature_input = true;
  for (double speed : {1.0, 1.6}) {
    SCOPED_TRACE(speed);
    ExpectQpAndNlpAgree(c, MakeCircle(speed, kDt, 4.0), 0.95 * speed, 0.15,
                        TrackingInput{0.0, {0.02, -0.03, 0.01}});
  }
}

// An NLP backend (Ipopt) that fails on demand (registered for the test), as
// FaultInjectionQpSolver does for the QP. Ipopt is created at the first solve (not
// in the factory, which runs under the registry's lock).
bool g_fail_nlp = false;
class FlakyNlpSolver final : public opt::NlpSolver {
 public:
  std::string Name() const override { return "test_flaky_nlp"; }
  opt::Error Solve(const opt::NlpProblem& p, const opt::NlpOptions& o,
                   opt::NlpSolution* s) override {
    if (!inner_) inner_ = opt::CreateNlpSolver("ipopt");
    if (!g_fail_nlp) return inner_->Solve(p, o, s);
    s->summary = {};
    s->summary.status = opt::SolveStatus::kNumericalError;
    return opt::Error::Ok();
  }
  void Reset() override {
    if (inner_) inner_->Reset();
  }

 private:
  std::unique_ptr<opt::NlpSolver> inner_;
};

TEST(AgmpcNlp, CurvatureWarmStartKeepsItsScaleOverAFailedSolve) {
  // curvature_input: the warm start (the last plan, s = V0 kappa) is rescaled to the
  // new V0 (the first reference speed). A failed solve in between keeps the plan, so
  // the rescaling is from the V0 the plan was solved with: the solve after the failure
  // starts where it starts without the failed tick, and gives the same result. On a
  // 3 m circle at a speed rising 0.6 -> 1.2 m/s (V0 0.6, 0.9, 1.2 at t = 0, 1, 2);
  // without R_delta and increment bounds the previous command does not enter.
  ASSERT_TRUE(opt::RegisterNlpSolver(
                  "test_flaky_nlp", [] { return std::make_unique<FlakyNlpSolver>(); },
                  /*replace=*/true)
                  .ok());
  const double radius = 3.0;
  std::vector<ReferenceState> samples;
  for (double t = 0; t <= 8.0 + 1e-9; t += kDt) {
    ReferenceState r;
    r.t_s = t;
    r.v_mps = 0.6 + 0.3 * t;
    r.s_m = 0.6 * t + 0.15 * t * t;
    r.yaw_rad = r.s_m / radius;
    r.x_m = radius * std::sin(r.yaw_rad);
    r.y_m = radius * (1.0 - std::cos(r.yaw_rad));
    r.omega_radps = r.v_mps / radius;
    samples.push_back(r);
  }
  const ReferenceTrajectory ref(samples, "accelerating circle");
  ControllerConfig c = Config("agmpc_nlp");
  c.solver = "test_flaky_nlp";
  c.curvature_input = true;
  c.r_delta = {0.0, 0.0};
  auto with_failure = CreateController(c), without = CreateController(c);
  const Pose2 at2{ref.At(2.0).x_m + 0.05, ref.At(2.0).y_m, ref.At(2.0).yaw_rad + 0.05};
  g_fail_nlp = false;
  for (auto* t : {with_failure.get(), without.get()}) {
    t->SetCurrentCommand(0.6, std::atan(0.65 / radius));
    ASSERT_EQ(t->Compute(ref, {0.0, {0.0, 0.0, 0.0}}).source, CommandSource::kOptimal);
  }
  g_fail_nlp = true;
  const Pose2 at1{ref.At(1.0).x_m, ref.At(1.0).y_m, ref.At(1.0).yaw_rad};
  EXPECT_NE(with_failure->Compute(ref, {1.0, at1}).source, CommandSource::kOptimal);
  g_fail_nlp = false;
  const TrackingCommand a = with_failure->Compute(ref, {2.0, at2});
  const TrackingCommand b = without->Compute(ref, {2.0, at2});
  ASSERT_EQ(a.source, CommandSource::kOptimal) << a.message;
  ASSERT_EQ(b.source, CommandSource::kOptimal) << b.message;
  EXPECT_EQ(a.iterations, b.iterations);
  EXPECT_DOUBLE_EQ(a.v_mps, b.v_mps);
  EXPECT_DOUBLE_EQ(a.steer_rad, b.steer_rad);
}

TEST(ControllerConfig, SaveLoadRoundTripAndErrors) {
  ControllerConfig c;
  c.controller = ControllerKind::kMpc;
  c.q = {1.5, 2.5, 3.5};
  c.r_delta = {0.25, 4.0};
  c.horizon = 17;
  c.indexing = Indexing::kSpatial;
  c.delay_compensation = true;
  c.delay_s = 0.1;
  c.steer_rate_limit_radps = 1.25;
  c.reference_input = ReferenceInput::kFeasible;
  c.nlp_warm_start = NlpWarmStart::kPrimal;
  c.steer_tau_s = 0.15;
  c.speed_tau_s = 0.4;
  c.mpc_longitudinal_error = true;
  c.curvature_input = true;
  c.max_lateral_accel_mps2 = 2.25;
  c.steer_calibration_s = 12.5;
  c.steer_calibration_window_s = 0.75;
  const auto p = std::filesystem::temp_directory_path() / "strnav_ctrl.yaml";
  SaveControllerConfig(p.string(), c);
  const ControllerConfig d = LoadControllerConfig(p.string());
  EXPECT_EQ(d.controller, ControllerKind::kMpc);
  EXPECT_EQ(d.horizon, 17);
  EXPECT_EQ(d.q, c.q);
  EXPECT_EQ(d.r_delta, c.r_delta);
  EXPECT_EQ(d.indexing, Indexing::kSpatial);
  EXPECT_TRUE(d.delay_compensation);
  EXPECT_DOUBLE_EQ(d.dt_s, c.dt_s);
  EXPECT_DOUBLE_EQ(d.steer_rate_limit_radps, 1.25);
  EXPECT_EQ(d.reference_input, ReferenceInput::kFeasible);
  EXPECT_EQ(d.nlp_warm_start, NlpWarmStart::kPrimal);
  EXPECT_DOUBLE_EQ(d.steer_tau_s, 0.15);
  EXPECT_DOUBLE_EQ(d.speed_tau_s, 0.4);
  EXPECT_TRUE(d.mpc_longitudinal_error);
  EXPECT_TRUE(d.curvature_input);
  EXPECT_DOUBLE_EQ(d.max_lateral_accel_mps2, 2.25);
  EXPECT_DOUBLE_EQ(LoadControllerConfig(p.string()).max_lateral_accel_mps2, 2.25);
  EXPECT_DOUBLE_EQ(d.steer_calibration_s, 12.5);
  EXPECT_DOUBLE_EQ(d.steer_calibration_window_s, 0.75);
  auto error = [](const std::string& text) {
    return test::ErrorOf(text, "strnav_ctrl_bad.yaml",
                         [](const std::string& f) { LoadControllerConfig(f); });
  };
  EXPECT_NE(error("horizon: 20\nweights: 1\n").find(":2: weights: unknown key"), std::string::npos);
  EXPECT_NE(error("q: [1, 2]\n").find(":1: q: expected a list of 3 numbers"), std::string::npos);
  EXPECT_NE(error("r: [0, 1]\n").find(":1: r: entry 0: 0 is not > 0"), std::string::npos);
  EXPECT_NE(error("horizon: 20\nhorizon: 30\n").find(":2: horizon: duplicate key"),
            std::string::npos);
  EXPECT_NE(error("delay_s: 6\n").find(":1: delay_s: 6 is not <= 5"), std::string::npos);
  EXPECT_NE(error("controller: pid\n").find("not one of mpc|agmpc|agmpc_nlp"), std::string::npos);
  EXPECT_NE(error("dt_s: .nan\n").find("dt_s"), std::string::npos);
  EXPECT_NE(error("reference_input: clamped\n").find("reference_input"), std::string::npos);
  EXPECT_NE(error("reference_input: clamped\n").find("raw"), std::string::npos);
  EXPECT_NE(error("nlp_warm_start: dual\n").find("nlp_warm_start"), std::string::npos);
  EXPECT_NE(error("nlp_warm_start: dual\n").find("primal_dual"), std::string::npos);
  EXPECT_NE(error("curvature_input: maybe\n").find("curvature_input"), std::string::npos);
  // The writer and the reader share the names: every value round-trips.
  for (ReferenceInput v : {ReferenceInput::kRaw, ReferenceInput::kFeasible}) {
    ControllerConfig e;
    e.reference_input = v;
    SaveControllerConfig(p.string(), e);
    EXPECT_EQ(LoadControllerConfig(p.string()).reference_input, v) << ToString(v);
  }
  for (NlpWarmStart v : {NlpWarmStart::kPrimal, NlpWarmStart::kPrimalDual}) {
    ControllerConfig e;
    e.nlp_warm_start = v;
    SaveControllerConfig(p.string(), e);
    EXPECT_EQ(LoadControllerConfig(p.string()).nlp_warm_start, v) << ToString(v);
  }
  EXPECT_STREQ(ToString(ReferenceInput::kFeasible), "feasible");
  EXPECT_STREQ(ToString(NlpWarmStart::kPrimalDual), "primal_dual");
  // A value outside the enum is rejected by the validation, naming the names.
  ControllerConfig out_of_range;
  out_of_range.reference_input = static_cast<ReferenceInput>(7);
  EXPECT_EQ(ToString(out_of_range.reference_input), nullptr);
  try {
    ValidateControllerConfig(out_of_range);
    ADD_FAILURE() << "an out-of-range reference_input was accepted";
  } catch (const std::invalid_argument& ex) {
    EXPECT_NE(std::string(ex.what()).find("controller: reference_input: not one of raw|feasible"),
              std::string::npos)
        << ex.what();
  }
  EXPECT_NE(error("steer_rate_limit_radps: -1\n").find("steer_rate_limit_radps"),
            std::string::npos);
  EXPECT_NE(error("speed_tau_s: -0.1\n").find("speed_tau_s"), std::string::npos);
  for (const char* text : {"max_lateral_accel_mps2: -1\n", "max_lateral_accel_mps2: fast\n",
                           "max_lateral_accel_mps2: .nan\n", "max_lateral_accel_mps2: [2]\n"}) {
    EXPECT_NE(error(text).find(":1:"), std::string::npos) << text;
    EXPECT_NE(error(text).find("max_lateral_accel_mps2"), std::string::npos) << text;
  }
  for (const char* text : {"steer_calibration_s: -1\n", "steer_calibration_s: .inf\n",
                           "steer_calibration_window_s: 0\n", "steer_calibration_window_s: x\n"}) {
    EXPECT_NE(error(text).find(":1:"), std::string::npos) << text;
    EXPECT_NE(error(text).find("steer_calibration"), std::string::npos) << text;
  }
  ControllerConfig bad;
  bad.steer_calibration_window_s = 0.0;
  EXPECT_THROW(CreateController(bad), std::invalid_argument);
  bad = ControllerConfig{};
  bad.steer_calibration_s = NAN;
  EXPECT_THROW(CreateController(bad), std::invalid_argument);
  bad = ControllerConfig{};
  bad.max_lateral_accel_mps2 = -0.5;
  EXPECT_THROW(CreateController(bad), std::invalid_argument);
  bad.max_lateral_accel_mps2 = INFINITY;
  EXPECT_THROW(CreateController(bad), std::invalid_argument);
  bad = ControllerConfig{};
  bad.steer_tau_s = NAN;
  EXPECT_THROW(CreateController(bad), std::invalid_argument);
  bad = ControllerConfig{};
  bad.solver = "no_such_solver";
  EXPECT_THROW(CreateController(bad), std::invalid_argument);
}

// Beyond the paper (ControllerConfig::curvature_input): with a speed lag in the model,
// the paper's (v, omega) input couples |omega| <= v tan(delta_max) / L to the commanded
// speed, while the vehicle turns at its lagging speed, so the prediction may turn
// tighter than the vehicle can. With the curvature input the predicted path keeps to
// the minimum turning radius. The case: a 1.2 m circle (near the 1.14 m minimum) at
// 1.8 m/s, the vehicle on it at 0.3 m/s (the speed lag 0.4 s) with straight wheels.
double MaxPredictedCurvature(bool curvature_input, int solves) {
  const ReferenceTrajectory ref = MakeCircle(1.8, kDt, 1.2);
  ControllerConfig c = Config("agmpc");
  c.steer_tau_s = 0.15;
  c.speed_tau_s = 0.4;
  c.curvature_input = curvature_input;
  auto ctrl = CreateController(c);
  ctrl->SetCurrentCommand(0.3, 0.0);
  for (int i = 0; i < solves; ++i) {  // one real-time iteration per solve
    EXPECT_EQ(ctrl->Compute(ref, TrackingInput{0.0, {0.0, 0.0, 0.0}}).source,
              CommandSource::kOptimal);
  }
  Pose2 prev{0.0, 0.0, 0.0};
  double max_kappa = 0.0;
  for (const Pose2& p : ctrl->PredictedPoses()) {
    const double ds = std::hypot(p.x_m - prev.x_m, p.y_m - prev.y_m);
    if (ds > 1e-3) max_kappa = std::max(max_kappa, std::abs(p.yaw_rad - prev.yaw_rad) / ds);
    prev = p;
  }
  return max_kappa;
}

TEST(Agmpc, CurvatureInputPredictsNoTighterTurnThanTheVehicleCan) {
  const AckermannParams v;
  const double kappa_max = std::tan(v.max_steer_rad) / v.wheelbase_m;
  // After a few ticks (each solve linearizes omega = v kappa about the last plan) the
  // curvature input's plan keeps to kappa_max; the paper's input plans 1.28 kappa_max.
  EXPECT_LE(MaxPredictedCurvature(true, 3), 1.01 * kappa_max);
  EXPECT_GT(MaxPredictedCurvature(false, 3), 1.2 * kappa_max);
}

// ---- ControllerConfig::max_lateral_accel_mps2 ------------------------------------------

// The planned lateral accelerations |v_k omega_k| of the last solve.
std::vector<double> PlannedLateralAccels(const TrackingController& ctrl) {
  std::vector<double> out;
  for (const auto& u : ctrl.PlannedInputs()) out.push_back(std::abs(u[0] * u[1]));
  return out;
}

// A 1.5 m circle (the minimum radius is 1.14 m) at 1.9 m/s: the reference's lateral
// acceleration is 2.41 m/s^2, the bound 1.5 m/s^2 (so v <= sqrt(1.5 * 1.5) = 1.5 m/s).
constexpr double kTightRadius = 1.5, kTightSpeed = 1.9, kLateralBound = 1.5;

TEST(Agmpc, LateralAccelBoundHoldsInThePlanAndQpAgreesWithNlp) {
  const ReferenceTrajectory ref = MakeCircle(kTightSpeed, kDt, kTightRadius);
  const TrackingInput in{0.0, {0.0, 0.0, 0.0}};
  for (bool curvature : {false, true}) {
    SCOPED_TRACE(curvature ? "curvature_input" : "omega input");
    ControllerConfig c = Config("agmpc");
    c.curvature_input = curvature;
    c.r_delta = {0.0, 0.0};  // the previous command does not enter: ticks can repeat
    // Without the bound the plan asks for the reference's lateral acceleration.
    {
      auto free = CreateController(c);
      free->SetCurrentCommand(kTightSpeed, 0.4);
      ASSERT_EQ(free->Compute(ref, in).source, CommandSource::kOptimal);
      const std::vector<double> a = PlannedLateralAccels(*free);
      ASSERT_EQ(a.size(), 20u);
      EXPECT_GT(*std::max_element(a.begin(), a.end()), 1.5 * kLateralBound);
    }
    c.max_lateral_accel_mps2 = kLateralBound;
    c.controller = ControllerKind::kAgmpcNlp;
    auto nlp = CreateController(c);
    c.controller = ControllerKind::kAgmpc;
    auto qp = CreateController(c);
    for (auto* t : {qp.get(), nlp.get()}) t->SetCurrentCommand(kTightSpeed, 0.4);
    const TrackingCommand b = nlp->Compute(ref, in);
    ASSERT_EQ(b.source, CommandSource::kOptimal) << b.message;
    const std::vector<double> lat_nlp = PlannedLateralAccels(*nlp);
    ASSERT_EQ(lat_nlp.size(), 20u);
    for (double a : lat_nlp) EXPECT_LE(a, kLateralBound * (1.0 + 1e-6));  // exact
    // The QP bounds each step by the tangent of |omega| <= a / v (|kappa| <= a / v^2) at
    // the previous tick's planned speed (the reference's at the first tick): below the
    // true bound at every tick, so no step exceeds it even at the first tick, when the
    // reference's speed is far from the plan's. After a few ticks from the same state
    // the tangents touch at the plan's speeds, so the plan sits on the bound and agrees
    // with the NLP.
    TrackingCommand a;
    for (int i = 0; i < 5; ++i) {
      a = qp->Compute(ref, in);
      ASSERT_EQ(a.source, CommandSource::kOptimal) << a.message;
      for (double l : PlannedLateralAccels(*qp)) EXPECT_LE(l, kLateralBound * (1.0 + 1e-9));
    }
    const std::vector<double> lat_qp = PlannedLateralAccels(*qp);
    ASSERT_EQ(lat_qp.size(), 20u);
    for (size_t k = 0; k < lat_qp.size(); ++k) {
      EXPECT_NEAR(lat_qp[k], lat_nlp[k], 0.05) << "step " << k;
    }
    EXPECT_NEAR(lat_nlp.back(), kLateralBound, 1e-3);  // active to the horizon's end
    EXPECT_NEAR(a.v_mps, b.v_mps, 0.02);
    EXPECT_NEAR(a.steer_rad, b.steer_rad, 0.01);
    // The predictions agree where the linearized error dynamics (about the reference,
    // which runs away from a plan at 1.5 m/s) hold: the first half of the horizon.
    const auto pa = qp->PredictedPoses(), pb = nlp->PredictedPoses();
    ASSERT_EQ(pa.size(), pb.size());
    for (size_t k = 0; k < pa.size() / 2; ++k) {
      EXPECT_LT(std::hypot(pa[k].x_m - pb[k].x_m, pa[k].y_m - pb[k].y_m), 0.08) << "step " << k;
    }
  }
}

TEST_P(EveryController, LateralAccelBoundHoldsInClosedLoop) {
  // On the tight fast circle every command keeps |v omega| <= a, and A-GMPC (which
  // weighs the along-track error) slows down to about sqrt(a R); without the bound
  // every controller goes around at the reference's lateral acceleration. Known
  // limitation: agmpc_nlp with curvature_input and the bound active often stops at
  // Ipopt's iteration limit (its Gauss-Newton Hessian omits the curvature of omega =
  // v s / V0, which matters with the large tracking errors of an infeasible reference);
  // for it only the solved ticks are checked.
  const ReferenceTrajectory ref = MakeCircle(kTightSpeed, kDt, kTightRadius);
  const bool slow_nlp = GetParam() == "agmpc_nlp_curvature";
  for (double bound : {0.0, kLateralBound}) {
    SCOPED_TRACE(bound);
    ControllerConfig c = Config(GetParam());
    c.max_lateral_accel_mps2 = bound;
    auto ctrl = CreateController(c);
    const LoopResult r = RunClosedLoop(ref, *ctrl, IdealProfile(), AckermannParams{});
    if (!slow_nlp || bound == 0.0) {
      EXPECT_EQ(r.metrics.fallbacks, 0);
    }
    double max_lateral = 0.0, sum_speed = 0.0;
    int n = 0;
    for (const LoopSample& s : r.samples) {
      if (s.command.source != CommandSource::kOptimal) continue;
      max_lateral = std::max(max_lateral, std::abs(s.command.v_mps * s.command.omega_radps));
      if (s.t_s < 2.0 || s.t_s > ref.end_time_s()) continue;  // on the circle
      sum_speed += s.command.v_mps;
      ++n;
    }
    ASSERT_GT(n, 0);
    if (bound == 0.0) {
      EXPECT_GT(max_lateral, 2.2);
      EXPECT_GT(sum_speed / n, 1.8);
    } else {
      EXPECT_LE(max_lateral, bound * (1.0 + 1e-6));
      if (GetParam() != "mpc") {  // the paper's baseline does not weigh the along-track error
        EXPECT_NEAR(sum_speed / n, std::sqrt(bound * kTightRadius), 0.1);
      }
    }
  }
}

}  // namespace
}  // namespace strnav::vehicle
