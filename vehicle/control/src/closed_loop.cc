#include "strnav/vehicle/closed_loop.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>

#include "strnav/common/atomic_file.h"
#include "strnav/common/params.h"
#include "strnav/common/stats.h"

namespace strnav::vehicle {
namespace {

// The solver times (us) and iterations of the ticks with an optimal command.
void AppendSolves(const std::vector<LoopSample>& samples, std::vector<double>* solve_us,
                  std::vector<double>* iterations) {
  for (const LoopSample& smp : samples) {
    if (smp.command.source == CommandSource::kOptimal) {
      solve_us->push_back(smp.command.solve_time_s * 1e6);
      iterations->push_back(smp.command.iterations);
    }
  }
}

SolveTimeStats SolveStats(const std::vector<double>& solve_us,
                          const std::vector<double>& iterations) {
  SolveTimeStats s;
  s.median_us = Percentile(solve_us, 0.5, 0.0);  // 0 when nothing was solved
  s.p99_us = Percentile(solve_us, 0.99, 0.0);
  s.max_us = solve_us.empty() ? 0.0 : *std::max_element(solve_us.begin(), solve_us.end());
  s.median_iterations = Percentile(iterations, 0.5, 0.0);
  s.mean_iterations =
      iterations.empty()
          ? 0.0
          : std::accumulate(iterations.begin(), iterations.end(), 0.0) / iterations.size();
  return s;
}

}  // namespace

LoopResult RunClosedLoop(const ReferenceTrajectory& ref, TrackingController& controller,
                         const Profile& profile, const AckermannParams& vehicle,
                         const ClosedLoopOptions& o) {
  ClosedLoopOptionsSchema().Validate(o);
  const int steps_per_tick = static_cast<int>(std::lround(o.sim_rate_hz / o.control_rate_hz));
  if (ref.empty()) throw std::invalid_argument("closed loop: empty reference");
  const double dt = 1.0 / o.sim_rate_hz, dt_c = 1.0 / o.control_rate_hz;
  Plant plant(profile.plant, vehicle, dt);
  const ReferenceState r0 = ref.samples().front();
  const double c0 = std::cos(r0.yaw_rad), s0 = std::sin(r0.yaw_rad);
  const Pose2 start{r0.x_m + c0 * o.start_offset.x_m - s0 * o.start_offset.y_m,
                    r0.y_m + s0 * o.start_offset.x_m + c0 * o.start_offset.y_m,
                    r0.yaw_rad + o.start_offset.yaw_rad};
  const double v0 = o.rolling_start ? r0.v_mps : 0.0;
  plant.Reset(start, v0, o.rolling_start ? SteeringFromYawRate(vehicle, v0, r0.omega_radps) : 0.0);
  controller.Reset();
  controller.SetCurrentCommand(v0, plant.state().steer_rad);
  CommandLimiter limiter(vehicle, o.limits);
  std::mt19937_64 rng(o.seed);
  std::normal_distribution<double> gauss(0.0, 1.0);
  const bool noisy = profile.feedback.source == FeedbackParams::Source::kNoisyTruth;

  LoopResult result;
  LoopMetrics& m = result.metrics;
  const double t_end = ref.end_time_s() - ref.start_time_s() + o.extra_time_s;
  const int ticks = static_cast<int>(std::floor(t_end / dt_c + 1e-9)) + 1;
  result.samples.reserve(ticks);
  int hint = 0;
  double sum_ct = 0, sum_pos = 0, sum_head = 0, sum_steer_rate = 0;
  double prev_steer = plant.state().steer_rad;
  const auto wall0 = std::chrono::steady_clock::now();
  m.completed = true;
  // Commands waiting for their latency (charge_compute_latency): (step, v, delta).
  double cmd_v = v0, cmd_delta = plant.state().steer_rad;
  double pending_v = cmd_v, pending_delta = cmd_delta;
  int pending_at = -1;
  int step = 0;
  int counted = 0;
  bool finished = false;
  for (int tick = 0; tick < ticks; ++tick) {
    const double t = tick * dt_c;
    const PlantState& s = plant.state();
    LoopSample smp;
    smp.t_s = t;
    smp.truth = s.pose;
    smp.measured = s.pose;
    if (noisy) {
      smp.measured.x_m += profile.feedback.position_sigma_m * gauss(rng);
      smp.measured.y_m += profile.feedback.position_sigma_m * gauss(rng);
      smp.measured.yaw_rad += profile.feedback.yaw_sigma_rad * gauss(rng);
    }
    smp.reference = ref.At(ref.start_time_s() + t);
    const PathProjection global = ref.Project(s.pose.x_m, s.pose.y_m);
    const PathProjection local = ref.Project(s.pose.x_m, s.pose.y_m, hint);
    hint = local.segment;
    smp.crosstrack_m = global.distance_m;
    smp.heading_error_rad = std::remainder(s.pose.yaw_rad - local.yaw_rad, 2.0 * M_PI);
    smp.command = controller.Compute(ref, {ref.start_time_s() + t, smp.measured});
    if (o.after_compute) o.after_compute(controller);
    limiter.Apply(ref, ref.start_time_s() + t, smp.measured, controller, &smp.command);
    smp.actual_speed_mps = s.v_mps;
    smp.actual_steer_rad = s.steer_rad;
    const TrackingCommand& c = smp.command;
    if (c.source != CommandSource::kOptimal) ++m.fallbacks;
    if (c.v_mps < -1e-9 || c.v_mps > vehicle.max_speed_mps + 1e-9 ||
        std::abs(c.steer_rad) > vehicle.max_steer_rad + 1e-9 || !std::isfinite(c.steer_rad)) {
      ++m.bound_violations;
    }
    {
      ++counted;
      sum_ct += smp.crosstrack_m * smp.crosstrack_m;
      const double dx = s.pose.x_m - smp.reference.x_m, dy = s.pose.y_m - smp.reference.y_m;
      sum_pos += dx * dx + dy * dy;
      sum_head += smp.heading_error_rad * smp.heading_error_rad;
      if (tick > 0) {
        const double rate = (c.steer_rad - prev_steer) / dt_c;
        sum_steer_rate += rate * rate;
      }
      m.max_crosstrack_m = std::max(m.max_crosstrack_m, smp.crosstrack_m);
    }
    prev_steer = c.steer_rad;
    result.samples.push_back(smp);
    const bool reached = local.s_m >= ref.length_m() - o.finish_tolerance_m &&
                         t >= 0.5 * (ref.end_time_s() - ref.start_time_s());
    if (reached && t >= ref.end_time_s() - ref.start_time_s() - 1e-9) {
      finished = true;
      break;
    }
    if (smp.crosstrack_m > o.divergence_m) {
      m.completed = false;
      m.failure = "diverged: cross-track " + std::to_string(smp.crosstrack_m) +
                  " m at t = " + std::to_string(t) + " s";
      break;
    }
    if (c.source == CommandSource::kStop && m.failure.empty()) {
      m.completed = false;
      m.failure = "controlled stop at t = " + std::to_string(t) + " s: " + c.message;
    }
    if (o.charge_compute_latency) {
      pending_v = c.v_mps;
      pending_delta = c.steer_rad;
      pending_at = step + static_cast<int>(std::ceil(c.total_time_s / dt));
    } else {
      cmd_v = c.v_mps;
      cmd_delta = c.steer_rad;
    }
    for (int i = 0; i < steps_per_tick; ++i, ++step) {
      if (pending_at >= 0 && step >= pending_at) {
        cmd_v = pending_v;
        cmd_delta = pending_delta;
        pending_at = -1;
      }
      plant.Step(cmd_v, cmd_delta);
    }
  }
  if (m.completed && !finished) {
    m.completed = false;
    m.failure = "did not reach the end of the path within " + params::Shortest(o.extra_time_s) +
                " s after the reference ended";
  }
  const int n = std::max(1, counted);
  m.rmse_crosstrack_m = std::sqrt(sum_ct / n);
  m.rmse_position_m = std::sqrt(sum_pos / n);
  m.rmse_heading_rad = std::sqrt(sum_head / n);
  m.steer_rate_rms_rad_s = n > 1 ? std::sqrt(sum_steer_rate / (n - 1)) : 0.0;
  std::vector<double> solve_us, iterations;
  AppendSolves(result.samples, &solve_us, &iterations);
  m.solve = SolveStats(solve_us, iterations);
  m.duration_s = result.samples.empty() ? 0.0 : result.samples.back().t_s;
  m.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return result;
}

SeedSweep RunClosedLoopSeeds(const ReferenceTrajectory& ref, TrackingController& controller,
                             const Profile& profile, const AckermannParams& vehicle,
                             const ClosedLoopOptions& options, int seeds) {
  if (seeds < 1 || seeds > kMaxNoiseSeeds) {
    throw std::invalid_argument("closed loop: the number of noise seeds must be in [1, " +
                                std::to_string(kMaxNoiseSeeds) + "], got " + std::to_string(seeds));
  }
  SeedSweep sweep;
  std::vector<double> solve_us, iterations;
  ClosedLoopOptions o = options;
  for (int i = 0; i < seeds; ++i) {
    o.seed = options.seed + static_cast<uint64_t>(i);
    LoopResult r = RunClosedLoop(ref, controller, profile, vehicle, o);
    sweep.seeds.push_back(o.seed);
    sweep.per_seed.push_back(r.metrics);
    AppendSolves(r.samples, &solve_us, &iterations);
    if (i == 0) sweep.first = std::move(r);
  }
  if (seeds == 1) {
    sweep.median = sweep.per_seed.front();
    return sweep;
  }
  auto median = [&](double LoopMetrics::*field) {
    std::vector<double> v;
    for (const LoopMetrics& m : sweep.per_seed) v.push_back(m.*field);
    return Percentile(v, 0.5);
  };
  LoopMetrics& m = sweep.median;
  m.rmse_crosstrack_m = median(&LoopMetrics::rmse_crosstrack_m);
  m.rmse_position_m = median(&LoopMetrics::rmse_position_m);
  m.rmse_heading_rad = median(&LoopMetrics::rmse_heading_rad);
  m.max_crosstrack_m = median(&LoopMetrics::max_crosstrack_m);
  m.steer_rate_rms_rad_s = median(&LoopMetrics::steer_rate_rms_rad_s);
  m.duration_s = median(&LoopMetrics::duration_s);
  m.solve = SolveStats(solve_us, iterations);
  m.completed = true;
  for (size_t i = 0; i < sweep.per_seed.size(); ++i) {
    const LoopMetrics& s = sweep.per_seed[i];
    m.fallbacks += s.fallbacks;
    m.bound_violations += s.bound_violations;
    m.wall_s += s.wall_s;
    if (!s.completed && m.completed) {
      m.completed = false;
      m.failure = "seed " + std::to_string(sweep.seeds[i]) + ": " + s.failure;
    }
  }
  return sweep;
}

PairedRatios CompareSeedBySeed(const std::vector<double>& baseline,
                               const std::vector<double>& candidate) {
  if (baseline.empty() || baseline.size() != candidate.size()) {
    throw std::invalid_argument("paired comparison: " + std::to_string(baseline.size()) +
                                " baseline and " + std::to_string(candidate.size()) +
                                " candidate values (must be equal and not zero)");
  }
  PairedRatios p;
  for (size_t i = 0; i < baseline.size(); ++i) {
    p.ratio_per_seed.push_back(candidate[i] / baseline[i]);
    if (candidate[i] < baseline[i]) ++p.wins;
  }
  p.median = Percentile(p.ratio_per_seed, 0.5);
  p.min = *std::min_element(p.ratio_per_seed.begin(), p.ratio_per_seed.end());
  p.max = *std::max_element(p.ratio_per_seed.begin(), p.ratio_per_seed.end());
  return p;
}

void WriteLoopCsv(const std::string& path, const LoopResult& r) {
  std::ostringstream o;
  o.precision(9);
  o << "t,x,y,yaw,x_meas,y_meas,yaw_meas,x_ref,y_ref,yaw_ref,v_ref,omega_ref,crosstrack,"
       "heading_error,cmd_v,cmd_omega,cmd_steer,actual_v,actual_steer,source,status,solve_us,"
       "iterations\n";
  for (const LoopSample& s : r.samples) {
    o << s.t_s << ',' << s.truth.x_m << ',' << s.truth.y_m << ',' << s.truth.yaw_rad << ','
      << s.measured.x_m << ',' << s.measured.y_m << ',' << s.measured.yaw_rad << ','
      << s.reference.x_m << ',' << s.reference.y_m << ',' << s.reference.yaw_rad << ','
      << s.reference.v_mps << ',' << s.reference.omega_radps << ',' << s.crosstrack_m << ','
      << s.heading_error_rad << ',' << s.command.v_mps << ',' << s.command.omega_radps << ','
      << s.command.steer_rad << ',' << s.actual_speed_mps << ',' << s.actual_steer_rad << ','
      << ToString(s.command.source) << ',' << opt::ToString(s.command.status) << ','
      << s.command.solve_time_s * 1e6 << ',' << s.command.iterations << '\n';
  }
  WriteFileAtomic(path, o.str());
}

}  // namespace strnav::vehicle
