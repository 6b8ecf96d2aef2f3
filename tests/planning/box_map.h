// Constructed maps of the Hybrid A* tests and benchmarks: rectangles on a walled grid.
#pragma once

#include <array>
#include <cmath>
#include <vector>

#include "strnav/planning/occupancy_grid.h"

namespace strnav::planning::testing_maps {

/// {x0, y0, x1, y1} in metres.
using Box = std::array<double, 4>;

/// A map of `w` x `h` metres at 0.05 m, walled round, with the cells whose centres lie in
/// a box occupied.
inline OccupancyGrid BoxMap(double w, double h, const std::vector<Box>& boxes) {
  const double res = 0.05;
  OccupancyGrid g(static_cast<int>(std::lround(w / res)), static_cast<int>(std::lround(h / res)),
                  res, 0.0, 0.0);
  for (int r = 0; r < g.height(); ++r) {
    for (int c = 0; c < g.width(); ++c) {
      const double x = (c + 0.5) * res, y = (r + 0.5) * res;
      bool occ = c == 0 || r == 0 || c == g.width() - 1 || r == g.height() - 1;
      for (const Box& b : boxes) occ = occ || (x >= b[0] && x <= b[2] && y >= b[1] && y <= b[3]);
      if (occ) g.set({c, r}, Cell::kOccupied);
    }
  }
  return g;
}

/// A dead-end corridor 1.4 m wide from x = 6 m to the east wall, off a yard.
inline OccupancyGrid DeadEndMap() { return BoxMap(16, 10, {{6, 0, 16, 4.3}, {6, 5.7, 16, 10}}); }
/// A kerbside slot 1.6 m long and 1.1 m deep between two boxes (x in [5, 6.6] m).
inline OccupancyGrid ParkingMap() { return BoxMap(14, 6, {{0, 0, 5.0, 1.1}, {6.6, 0, 14, 1.1}}); }

}  // namespace strnav::planning::testing_maps
