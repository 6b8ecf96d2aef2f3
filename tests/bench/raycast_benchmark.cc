// Micro-benchmarks of the simulator's ray casting on the demo map (raster columns,
// the demo scenario's objects and agents): one ray at a time (Scene::Cast) and one
// 16-ring LiDAR column at a time (Scene::CastFan), from seeded random free positions.
#include <cmath>
#include <random>

#include <benchmark/benchmark.h>

#include "strnav/planning/map_io.h"
#include "strnav/vehicle/scenario.h"
#include "strnav/vehicle/scene_from_grid.h"

namespace {

using namespace strnav;

struct Setup {
  vehicle::Scene scene;
  std::vector<Eigen::Vector3d> origins;
  std::vector<double> azimuths;
  Setup() {
    vehicle::Scenario sc =
        vehicle::LoadScenario(std::string(STRNAV_SOURCE_DIR) + "/data/scenarios/demo_drive.yaml");
    vehicle::AddGridToScene(planning::LoadRosMap(sc.map->path), sc.map->height_m, &sc.scene);
    scene = sc.scene;
    std::mt19937_64 rng(11);
    std::uniform_real_distribution<double> ux(1, 59), uy(1, 39), ua(0, 2 * M_PI);
    while (origins.size() < 512) {
      const Eigen::Vector3d o(ux(rng), uy(rng), 0.8);
      // Keep origins outside the solids.
      if (scene.Cast(o, {0, 0, 1}, 1.0, 0.0).range_m > 0.0) {
        origins.push_back(o);
        azimuths.push_back(ua(rng));
      }
    }
  }
};

const Setup& Demo() {
  static const Setup s;
  return s;
}

Eigen::Vector3d Ray(double az, int ring) {
  const double el = (-15 + 2 * ring) * M_PI / 180;
  return {std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el)};
}

void BM_CastRay(benchmark::State& state) {
  const Setup& s = Demo();
  size_t i = 0;
  for (auto _ : state) {
    const size_t k = i++ % s.origins.size();
    for (int ring = 0; ring < 16; ++ring) {
      benchmark::DoNotOptimize(s.scene.Cast(s.origins[k], Ray(s.azimuths[k], ring), 50.0, 1.0));
    }
  }
  state.SetItemsProcessed(state.iterations() * 16);  // rays
}
BENCHMARK(BM_CastRay);

void BM_CastFan16(benchmark::State& state) {
  const Setup& s = Demo();
  vehicle::AgentSnapshot agents;
  s.scene.AgentPositions(1.0, &agents);
  Eigen::Vector3d dirs[16];
  vehicle::RayHit hits[16];
  size_t i = 0;
  for (auto _ : state) {
    const size_t k = i++ % s.origins.size();
    for (int ring = 0; ring < 16; ++ring) dirs[ring] = Ray(s.azimuths[k], ring);
    s.scene.CastFan(s.origins[k], dirs, 16, 50.0, agents, hits);
    benchmark::DoNotOptimize(hits);
  }
  state.SetItemsProcessed(state.iterations() * 16);  // rays
}
BENCHMARK(BM_CastFan16);

}  // namespace
