#include "bench_qp.h"

#include "stats.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <random>

#include <fmt/format.h>

#include "strnav/optimization/active_set_qp.h"
#include "strnav/optimization/ipopt_backend.h"
#include "strnav/optimization/random_qp.h"
#include "strnav/vehicle/closed_loop.h"
#include "track_commands.h"

namespace strnav::app {
namespace {

using opt::QpSolution;
using opt::SolveStatus;

// Outcome tally of one backend.
struct Tally {
  int problems = 0;
  int status_errors = 0;
  double max_kkt = 0.0;
  double max_known_error = 0.0;
  std::map<int, std::vector<double>> times_us;  // by size
  std::vector<std::string> first_errors;

  void Add(const opt::RandomQp& q, const QpSolution& s, double us, int n, int index) {
    ++problems;
    times_us[n].push_back(us);
    if (s.summary.status != q.expected_status) {
      ++status_errors;
      if (first_errors.size() < 5) {
        first_errors.push_back(fmt::format(
            "problem {} ({}, n = {}): expected {}, got {}", index, opt::ToString(q.kind), n,
            opt::ToString(q.expected_status), opt::ToString(s.summary.status)));
      }
      return;
    }
    if (s.summary.status != SolveStatus::kSolved) return;
    opt::QpSummary k;
    max_kkt = std::max(max_kkt, opt::KktResidual(q.problem, s, &k));
    if (q.known_solution.size() > 0) {
      max_known_error =
          std::max(max_known_error, (s.z - q.known_solution).lpNorm<Eigen::Infinity>());
    }
  }
  nlohmann::json Json() const {
    nlohmann::json j = {{"problems", problems},
                        {"status_errors", status_errors},
                        {"max_kkt_residual", max_kkt},
                        {"max_known_solution_error", max_known_error}};
    for (const auto& [n, t] : times_us) {
      j["sizes"][std::to_string(n)] = {
          {"median_us", Percentile(t, 0.5)}, {"p99_us", Percentile(t, 0.99)}, {"count", t.size()}};
    }
    if (!first_errors.empty()) j["first_status_errors"] = first_errors;
    return j;
  }
};

}  // namespace

nlohmann::json RunBenchQpRandom(const BenchQpOptions& o) {
  const int kSizes[] = {20, 40, 60, 80};
  std::mt19937_64 rng(o.seed);
  opt::ActiveSetQpSolver active_set;
  opt::IpoptQpSolver ipopt;
  opt::QpOptions cold;  // every problem is unrelated to the last: no warm start
  cold.warm_start = false;
  Tally as_tally, ip_tally;
  std::map<std::string, int> kinds;
  double max_diff = 0.0;
  const auto t0 = std::chrono::steady_clock::now();
  for (int i = 0; i < o.problems; ++i) {
    const int n = kSizes[i % 4];
    const auto kind = static_cast<opt::RandomQpKind>((i / 4) % 4);
    const opt::RandomQp q = opt::GenerateRandomQp(n, kind, rng);
    ++kinds[opt::ToString(kind)];
    auto timed = [&](opt::QpSolver& solver, QpSolution* s) {
      const auto a = std::chrono::steady_clock::now();
      const opt::Error e = solver.Solve(q.problem, cold, s);
      const auto b = std::chrono::steady_clock::now();
      if (!e.ok()) throw std::runtime_error("problem " + std::to_string(i) + ": " + e.message);
      return std::chrono::duration<double, std::micro>(b - a).count();
    };
    QpSolution a;
    as_tally.Add(q, a, timed(active_set, &a), n, i);
    if (o.ipopt_every > 0 && i % o.ipopt_every == 0) {
      QpSolution b;
      ip_tally.Add(q, b, timed(ipopt, &b), n, i);
      if (a.summary.status == SolveStatus::kSolved && b.summary.status == SolveStatus::kSolved) {
        max_diff = std::max(max_diff, (a.z - b.z).lpNorm<Eigen::Infinity>());
      }
    }
    if (!o.quiet && (i + 1) % 1000 == 0) {
      const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      fmt::print(stderr, "  {:>6}/{} problems, {:.1f} s\n", i + 1, o.problems, s);
    }
  }

  nlohmann::json j;
  j["problems"] = as_tally.problems;
  j["seed"] = o.seed;
  j["status_errors"] = as_tally.status_errors;
  j["max_kkt_residual"] = as_tally.max_kkt;
  j["kinds"] = kinds;
  j["active_set"] = as_tally.Json();
  j["ipopt"] = ip_tally.Json();
  j["ipopt"]["max_solution_diff"] = max_diff;
  j["ipopt_every"] = o.ipopt_every;

  fmt::print("B4 random QPs: {} problems (seed {}; kinds {}), sizes 20/40/60/80\n", o.problems,
             o.seed, nlohmann::json(kinds).dump());
  fmt::print("{:<12}{:>10}{:>15}{:>18}\n", "backend", "problems", "status errors",
             "max KKT residual");
  for (const auto& [name, t] :
       {std::pair{"active_set", &as_tally}, std::pair{"ipopt", &ip_tally}}) {
    fmt::print("{:<12}{:>10}{:>15}{:>18.2e}\n", name, t->problems, t->status_errors, t->max_kkt);
  }
  fmt::print("\n{:>6}{:>16}{:>14}{:>16}{:>14}{:>10}\n", "n", "active_set med", "p99", "ipopt med",
             "p99", "ratio");
  for (int n : kSizes) {
    const auto& ta = as_tally.times_us[n];
    const auto& ti = ip_tally.times_us[n];
    const double ma = Percentile(ta, 0.5), mi = Percentile(ti, 0.5);
    j["sizes"][std::to_string(n)] = {{"active_set_median_us", ma},
                                     {"active_set_p99_us", Percentile(ta, 0.99)},
                                     {"ipopt_median_us", mi},
                                     {"ipopt_p99_us", Percentile(ti, 0.99)},
                                     {"ipopt_over_active_set", mi / ma}};
    fmt::print("{:>6}{:>13.1f} us{:>11.1f} us{:>13.1f} us{:>11.1f} us{:>9.1f}x\n", n, ma,
               Percentile(ta, 0.99), mi, Percentile(ti, 0.99), mi / ma);
  }
  fmt::print("max |z_active_set - z_ipopt| on problems both solved: {:.2e}\n", max_diff);
  for (const auto* t : {&as_tally, &ip_tally}) {
    for (const auto& e : t->first_errors) fmt::print("status error: {}\n", e);
  }
  return nlohmann::json{{"random", j}};
}

namespace {

// The QPs of consecutive A-GMPC control ticks on one reference (realistic profile),
// solved by the warm and cold active set and by Ipopt; the record of one B4 set.
nlohmann::json MeasureAgmpcQps(const BenchQpAgmpcOptions& o, const std::string& trajectory,
                               double speed_mps, const std::string& label) {
  const vehicle::Profile profile = LoadProfileByName("realistic");
  vehicle::ControllerConfig c = MakeControllerConfig(o.vehicle, o.config, "agmpc", profile, false);
  c.horizon = 20;  // B4 is defined at horizon 20 (docs/benchmarks.md), whatever the config's
  // Collect the QPs along the reference (looping it until there are enough).
  std::vector<opt::QpProblem> qps;
  const vehicle::ReferenceTrajectory ref = vehicle::MakeReference(trajectory, speed_mps, 0.01);
  auto ctrl = vehicle::CreateController(c);
  vehicle::ClosedLoopOptions lo;
  lo.seed = o.seed;
  lo.after_compute = [&](const vehicle::TrackingController& t) {
    if (static_cast<int>(qps.size()) < o.problems && t.last_qp()) qps.push_back(*t.last_qp());
  };
  while (static_cast<int>(qps.size()) < o.problems) {
    const size_t before = qps.size();
    vehicle::RunClosedLoop(ref, *ctrl, profile, c.vehicle, lo);
    if (qps.size() == before) throw std::runtime_error("bench qp: the loop produced no QPs");
    ++lo.seed;
  }
  opt::ActiveSetQpSolver warm_solver, cold_solver;
  opt::IpoptQpSolver ipopt;
  opt::QpOptions warm, cold;
  cold.warm_start = false;
  std::vector<double> t_warm, t_cold, t_ipopt;
  double max_diff = 0.0;
  int mismatches = 0, active = 0, active_total = 0, active_max = 0;
  double touch = 0.0;
  auto timed = [&touch](opt::QpSolver& s, const opt::QpProblem& q, const opt::QpOptions& op,
                        QpSolution* sol) {
    // In the loop the QP was just built and sits in cache: read it before timing so
    // every backend starts alike.
    touch += q.H.sum() + q.A.sum() + q.g.sum();
    const auto a = std::chrono::steady_clock::now();
    const opt::Error e = s.Solve(q, op, sol);
    const auto b = std::chrono::steady_clock::now();
    if (!e.ok()) throw std::runtime_error("bench qp: " + e.message);
    return std::chrono::duration<double, std::micro>(b - a).count();
  };
  // Three passes, one backend each, so that no backend runs with caches the other
  // one just flushed (in the loop only one solver runs).
  std::vector<QpSolution> as(qps.size()), ip(qps.size());
  for (size_t k = 0; k < qps.size(); ++k)
    t_warm.push_back(timed(warm_solver, qps[k], warm, &as[k]));
  for (size_t k = 0; k < qps.size(); ++k) {
    QpSolution b;
    t_cold.push_back(timed(cold_solver, qps[k], cold, &b));
  }
  for (size_t k = 0; k < qps.size(); ++k) t_ipopt.push_back(timed(ipopt, qps[k], cold, &ip[k]));
  for (size_t k = 0; k < qps.size(); ++k) {
    const QpSolution &a = as[k], &i = ip[k];
    active += a.summary.active_constraints > 0;
    active_total += a.summary.active_constraints;
    active_max = std::max(active_max, a.summary.active_constraints);
    if (a.summary.status != i.summary.status) {
      ++mismatches;
    } else if (a.summary.status == SolveStatus::kSolved) {
      max_diff = std::max(max_diff, (a.z - i.z).lpNorm<Eigen::Infinity>());
    }
  }
  if (!std::isfinite(touch)) throw std::runtime_error("bench qp: non-finite QP data");
  nlohmann::json j;
  j["trajectory"] = trajectory;
  j["speed_mps"] = speed_mps;
  j["problems"] = qps.size();
  j["horizon"] = c.horizon;
  j["variables"] = qps.front().num_variables();
  j["rows"] = qps.front().num_rows();
  j["with_active_constraints"] = active;
  j["active_constraints_total"] = active_total;
  j["active_constraints_max"] = active_max;
  j["active_set"] = {{"median_us", Percentile(t_warm, 0.5)},
                     {"p99_us", Percentile(t_warm, 0.99)},
                     {"cold_median_us", Percentile(t_cold, 0.5)},
                     {"cold_p99_us", Percentile(t_cold, 0.99)}};
  j["ipopt"] = {{"median_us", Percentile(t_ipopt, 0.5)}, {"p99_us", Percentile(t_ipopt, 0.99)}};
  j["max_solution_diff"] = max_diff;
  j["status_mismatches"] = mismatches;
  j["ipopt_over_active_set"] = Percentile(t_ipopt, 0.5) / Percentile(t_warm, 0.5);
  fmt::print(
      "B4 A-GMPC QPs{}: {} problems on the {} at {:.1f} m/s (horizon {}, {} variables, {} rows; "
      "{} with active constraints, {} active in all, at most {} in one)\n"
      "  active_set warm  median {:.1f} us  p99 {:.1f} us\n"
      "  active_set cold  median {:.1f} us  p99 {:.1f} us\n"
      "  ipopt            median {:.1f} us  p99 {:.1f} us   ({:.0f}x the warm active set)\n"
      "  max |z_active_set - z_ipopt| {:.2e}, status mismatches {}\n",
      label, qps.size(), trajectory, speed_mps, c.horizon, j["variables"].get<int>(),
      j["rows"].get<int>(), active, active_total, active_max, Percentile(t_warm, 0.5),
      Percentile(t_warm, 0.99), Percentile(t_cold, 0.5), Percentile(t_cold, 0.99),
      Percentile(t_ipopt, 0.5), Percentile(t_ipopt, 0.99), j["ipopt_over_active_set"].get<double>(),
      max_diff, mismatches);
  return j;
}

}  // namespace

nlohmann::json RunBenchQpAgmpc(const BenchQpAgmpcOptions& o) {
  nlohmann::json j = MeasureAgmpcQps(o, "lemniscate", 1.1, "");
  // The second set, where the bounds are active (the square's corners at 1.5 m/s:
  // the turn-rate coupling and the steering-rate increments), under its own key.
  if (o.constrained_set) j["constrained"] = MeasureAgmpcQps(o, "square", 1.5, " (constrained set)");
  return j;
}

}  // namespace strnav::app
