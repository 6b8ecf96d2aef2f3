// `strnav bench qp --random`: the B4 robustness and timing benchmark of the QP
// backends on random convex QPs with known outcomes (see docs/benchmarks.md).
#pragma once

#include <cstdint>
#include <string>

#include <nlohmann/json.hpp>

namespace strnav::app {

struct BenchQpOptions {
  int problems = 10000;  ///< random QPs in all
  unsigned seed = 42;
  int ipopt_every = 1;  ///< solve every k-th problem with Ipopt too (0: never)
  bool quiet = false;   ///< no progress lines
};

/// Runs the benchmark, prints the table on stdout, returns the JSON record
/// {"random": {...}}.
nlohmann::json RunBenchQpRandom(const BenchQpOptions& options);

struct BenchQpAgmpcOptions {
  int problems = 1000;          ///< QPs taken from consecutive control ticks
  uint64_t seed = 1;            ///< feedback noise of the closed loop
  std::string config;           ///< controller YAML (the B3 realistic one by default; horizon 20)
  std::string vehicle;          ///< vehicle YAML
  bool constrained_set = true;  ///< also the square at 1.5 m/s (key "constrained")
};

/// B4 on the A-GMPC condensed QP at horizon 20: the QPs of a closed-loop A-GMPC run
/// on the lemniscate (realistic profile, 1.1 m/s), solved by the active-set backend
/// (warm-started in sequence, as in the loop, and cold) and by Ipopt; returns
/// {"problems", "horizon", "active_set": {median_us, p99_us, cold_median_us,
/// cold_p99_us}, "ipopt": {median_us, p99_us}, "max_solution_diff",
/// "ipopt_over_active_set", "status_mismatches", "with_active_constraints",
/// "active_constraints_total", "active_constraints_max", "trajectory", "speed_mps"}
/// and, with constrained_set, the same record under "constrained" for the QPs of the
/// square at 1.5 m/s, where the turn-rate and steering-rate bounds are active.
nlohmann::json RunBenchQpAgmpc(const BenchQpAgmpcOptions& options);

}  // namespace strnav::app
