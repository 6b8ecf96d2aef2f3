#include "map_drawing.h"

#include <algorithm>
#include <cmath>

namespace strnav::planning::drawing {
namespace {

// Calls f(col, row, x, y) for every cell whose centre (x, y) lies in the box.
template <typename F>
void ForCellsIn(OccupancyGrid* g, double x0, double y0, double x1, double y1, F f) {
  const double res = g->resolution_m();
  const int c0 = std::max(0, static_cast<int>(std::floor(x0 / res - 0.5)));
  const int c1 = std::min(g->width() - 1, static_cast<int>(std::ceil(x1 / res - 0.5)));
  const int r0 = std::max(0, static_cast<int>(std::floor(y0 / res - 0.5)));
  const int r1 = std::min(g->height() - 1, static_cast<int>(std::ceil(y1 / res - 0.5)));
  for (int r = r0; r <= r1; ++r) {
    for (int c = c0; c <= c1; ++c) f(c, r, (c + 0.5) * res, (r + 0.5) * res);
  }
}

}  // namespace

void FillRect(OccupancyGrid* g, double x0, double y0, double x1, double y1, Cell value) {
  const double res = g->resolution_m();
  const int r1 = std::min(g->height(), static_cast<int>(std::ceil(y1 / res)));
  const int c1 = std::min(g->width(), static_cast<int>(std::ceil(x1 / res)));
  for (int r = std::max(0, static_cast<int>(std::floor(y0 / res))); r < r1; ++r) {
    for (int c = std::max(0, static_cast<int>(std::floor(x0 / res))); c < c1; ++c) {
      g->set({c, r}, value);
    }
  }
}

void FillDisk(OccupancyGrid* g, double cx, double cy, double radius) {
  ForCellsIn(g, cx - radius, cy - radius, cx + radius, cy + radius,
             [&](int c, int r, double x, double y) {
               if (std::hypot(x - cx, y - cy) <= radius) g->set({c, r}, Cell::kOccupied);
             });
}

void FillRotatedRect(OccupancyGrid* g, double cx, double cy, double length, double width,
                     double yaw_rad) {
  const double co = std::cos(yaw_rad), si = std::sin(yaw_rad);
  const double ex = 0.5 * (std::abs(co) * length + std::abs(si) * width);
  const double ey = 0.5 * (std::abs(si) * length + std::abs(co) * width);
  ForCellsIn(g, cx - ex, cy - ey, cx + ex, cy + ey, [&](int c, int r, double x, double y) {
    const double u = co * (x - cx) + si * (y - cy), v = -si * (x - cx) + co * (y - cy);
    if (std::abs(u) <= 0.5 * length && std::abs(v) <= 0.5 * width) g->set({c, r}, Cell::kOccupied);
  });
}

}  // namespace strnav::planning::drawing
