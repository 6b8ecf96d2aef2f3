// `strnav bench qp --random`: the B4 robustness and timing benchmark of the QP
// backends on random convex QPs with known outcomes (see ../shared/BENCHMARKS.md).
#pragma once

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

}  // namespace strnav::app
