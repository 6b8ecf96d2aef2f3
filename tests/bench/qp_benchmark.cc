// Micro-benchmarks of the QP backends at 20, 40 and 80 variables on random feasible
// problems with known solutions (seeded), cold and warm-started.
#include <random>

#include <benchmark/benchmark.h>

#include "strnav/optimization/active_set_qp.h"
#include "strnav/optimization/ipopt_backend.h"
#include "strnav/optimization/random_qp.h"

namespace {

using namespace strnav::opt;

std::vector<RandomQp> Problems(int n, int count) {
  std::mt19937_64 rng(1000 + n);
  std::vector<RandomQp> out;
  for (int i = 0; i < count; ++i)
    out.push_back(GenerateRandomQp(n, RandomQpKind::kKnownSolution, rng));
  return out;
}

template <typename Solver>
void Cold(benchmark::State& state) {
  const auto problems = Problems(static_cast<int>(state.range(0)), 16);
  Solver solver;
  QpOptions o;
  o.warm_start = false;
  QpSolution s;
  size_t i = 0;
  for (auto _ : state) {
    solver.Solve(problems[i++ % problems.size()].problem, o, &s);
    benchmark::DoNotOptimize(s.z.data());
  }
}

// A problem re-solved after a small change of g, as between MPC steps.
void ActiveSetWarm(benchmark::State& state) {
  auto problems = Problems(static_cast<int>(state.range(0)), 1);
  QpProblem p = problems[0].problem;
  ActiveSetQpSolver solver;
  QpSolution s;
  solver.Solve(p, {}, &s);
  double sign = 1.0;
  for (auto _ : state) {
    p.g.array() += sign * 1e-3;
    sign = -sign;
    solver.Solve(p, {}, &s);
    benchmark::DoNotOptimize(s.z.data());
  }
}

BENCHMARK_TEMPLATE(Cold, ActiveSetQpSolver)
    ->Name("ActiveSetCold")
    ->Arg(20)
    ->Arg(40)
    ->Arg(80)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(ActiveSetWarm)->Arg(20)->Arg(40)->Arg(80)->Unit(benchmark::kMicrosecond);
BENCHMARK_TEMPLATE(Cold, IpoptQpSolver)
    ->Name("IpoptCold")
    ->Arg(20)
    ->Arg(40)
    ->Arg(80)
    ->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
