// Micro-benchmarks of Reeds-Shepp paths and Hybrid A* (set-up outside the loop):
// - ReedsShepp/length, ReedsShepp/shortest: 1000 seeded random pose pairs within 8 m, one
//   pair per iteration in turn (radius 1.13 m, the default vehicle's);
// - HybridAStar/<case>: one query of `strnav plan --planner hybrid`'s options with the
//   body a 0.45 m disc half a wheelbase ahead and the 2-D heuristic on 0.2 m cells (built once):
//   the dead end and the kerbside slot of the tests, and on the demo map a leg east (12, 20, 0) ->
//   (55, 28, 0) and the same ending turned round (yaw pi).
#include <memory>
#include <random>
#include <vector>

#include <benchmark/benchmark.h>

#include "../planning/box_map.h"
#include "strnav/planning/demo_map.h"
#include "strnav/planning/hybrid_astar.h"
#include "strnav/planning/reeds_shepp.h"

namespace {

using namespace strnav::planning;
using strnav::vehicle::Pose2;

const std::vector<std::pair<Pose2, Pose2>>& PosePairs() {
  static const auto pairs = [] {
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> xy(-8.0, 8.0), yaw(-M_PI, M_PI);
    std::vector<std::pair<Pose2, Pose2>> out;
    for (int k = 0; k < 1000; ++k)
      out.push_back({{xy(rng), xy(rng), yaw(rng)}, {xy(rng), xy(rng), yaw(rng)}});
    return out;
  }();
  return pairs;
}

void RsLength(benchmark::State& state) {
  size_t k = 0;
  for (auto _ : state) {
    const auto& [s, g] = PosePairs()[k++ % PosePairs().size()];
    benchmark::DoNotOptimize(ReedsSheppLength(s, g, 1.13));
  }
}
BENCHMARK(RsLength)->Name("ReedsShepp/length")->Unit(benchmark::kMicrosecond);

void RsShortest(benchmark::State& state) {
  size_t k = 0;
  for (auto _ : state) {
    const auto& [s, g] = PosePairs()[k++ % PosePairs().size()];
    benchmark::DoNotOptimize(ShortestReedsShepp(s, g, 1.13).pieces.size());
  }
}
BENCHMARK(RsShortest)->Name("ReedsShepp/shortest")->Unit(benchmark::kMicrosecond);

void Hybrid(benchmark::State& state, const OccupancyGrid* (*map)(), Pose2 start, Pose2 goal) {
  const OccupancyGrid& raw = *map();
  const strnav::vehicle::AckermannParams vehicle;
  const CircleFootprint fp = CircleFootprint::Disc(vehicle, 0.45);
  const auto hits = FootprintCollisionTest(raw, fp);
  const HybridAStarOptions o = HybridAStarOptions::Planner();
  const ObstacleDistance od(ReferencePointSpace(raw, fp), goal.x_m, goal.y_m, o.xy_resolution_m);
  HybridAStarResult r;
  for (auto _ : state) {
    r = PlanHybridAStar(start, goal, vehicle, hits, o, &od);
    benchmark::DoNotOptimize(r.segments.data());
  }
  if (!r.found) state.SkipWithError(r.message.c_str());
  state.counters["expansions"] = r.expansions;
  state.counters["length_m"] = r.length_m;
  state.counters["gear_changes"] = r.gear_changes;
}
const OccupancyGrid* DeadEnd() {
  static const OccupancyGrid g = testing_maps::DeadEndMap();
  return &g;
}
const OccupancyGrid* Parking() {
  static const OccupancyGrid g = testing_maps::ParkingMap();
  return &g;
}
const OccupancyGrid* Demo() {
  static const OccupancyGrid g = MakeDemoMap();
  return &g;
}
BENCHMARK_CAPTURE(Hybrid, dead_end, DeadEnd, Pose2{13, 5, 0}, Pose2{3, 5, M_PI})
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(Hybrid, parking, Parking, Pose2{6.5, 2.4, 0}, Pose2{5.5, 0.6, 0})
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(Hybrid, demo_east, Demo, Pose2{12, 20, 0}, Pose2{55, 28, 0})
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(Hybrid, demo_turned_round, Demo, Pose2{12, 20, 0}, Pose2{55, 28, M_PI})
    ->Unit(benchmark::kMillisecond);

}  // namespace
