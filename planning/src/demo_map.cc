#include "strnav/planning/demo_map.h"

#include <cmath>
#include <random>

#include "map_drawing.h"

namespace strnav::planning {
namespace {

using drawing::FillDisk;
using drawing::FillRect;

bool Inside(double x, double y, double x0, double y0, double x1, double y1, double margin) {
  return x > x0 - margin && x < x1 + margin && y > y0 - margin && y < y1 + margin;
}

}  // namespace

OccupancyGrid MakeDemoMap(const DemoMapOptions& o) {
  const int w = static_cast<int>(std::lround(o.width_m / o.resolution_m));
  const int h = static_cast<int>(std::lround(o.height_m / o.resolution_m));
  OccupancyGrid g(w, h, o.resolution_m, 0.0, 0.0, Cell::kFree);
  const double W = o.width_m, H = o.height_m;
  // Boundary wall, 0.3 m thick.
  FillRect(&g, 0, 0, W, 0.3);
  FillRect(&g, 0, H - 0.3, W, H);
  FillRect(&g, 0, 0, 0.3, H);
  FillRect(&g, W - 0.3, 0, W, H);
  // Buildings outside the road loop (the loop runs 6 m wide around the central block
  // [16, 44] x [12, 28]: its lanes are [10, 16] and [44, 50] in x, [6, 12] and
  // [28, 34] in y).
  struct Box {
    double x0, y0, x1, y1;
  };
  const Box buildings[] =
      {
          {2, 36, 14, 39.5}, {18, 35.5, 30, 39.5}, {34, 36, 46, 39.5}, {51, 30, 58, 38},
          {2, 14, 8, 26},    {52, 14, 58, 24},     {36, 1.5, 42, 5},   {46, 1.5, 58, 5},
          {20, 16, 30, 24},  // central block: a building ...
      };
  for (const Box& b : buildings) FillRect(&g, b.x0, b.y0, b.x1, b.y1);
  // ... and a pond-like courtyard wall in the central block.
  FillRect(&g, 34, 15, 40, 16);
  FillRect(&g, 34, 15, 35, 25);
  // Parking area south-west of the loop: two rows of parked cars (4.5 m x 1.8 m)
  // with an aisle between them and one free bay in the second row.
  for (int k = 0; k < 3; ++k) {
    const double x = 1.5 + k * 2.6;
    FillRect(&g, x, 1.0, x + 1.8, 5.5);
    if (k != 1) FillRect(&g, x, 9.0, x + 1.8, 13.5);
  }
  // Trees: discs of 0.3-0.6 m radius, kept off the road loop and the buildings.
  std::mt19937 rng(o.seed);
  std::uniform_real_distribution<double> ux(1.0, W - 1.0), uy(1.0, H - 1.0), ur(0.3, 0.6);
  int placed = 0;
  for (int attempt = 0; attempt < 2000 && placed < 45; ++attempt) {
    const double x = ux(rng), y = uy(rng), r = ur(rng);
    const bool on_road = (Inside(x, y, 10, 6, 50, 34, 0.5) && !Inside(x, y, 16, 12, 44, 28, -0.8));
    bool clash = on_road || Inside(x, y, 0, 0, 10, 14, 0.5);  // parking
    for (const Box& b : buildings) clash = clash || Inside(x, y, b.x0, b.y0, b.x1, b.y1, 1.5);
    if (clash) continue;
    FillDisk(&g, x, y, r);
    ++placed;
  }
  return g;
}

}  // namespace strnav::planning
