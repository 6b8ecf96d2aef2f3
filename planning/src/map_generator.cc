#include "strnav/planning/map_generator.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>

#include <fmt/format.h>

#include "map_drawing.h"
#include "strnav/planning/map_io.h"

namespace strnav::planning {
namespace {

using drawing::FillDisk;
using drawing::FillRect;
using drawing::FillRotatedRect;

class Draw {
 public:
  explicit Draw(unsigned seed) : rng_(seed) {}
  double U(double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng_); }
  int I(int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(rng_); }
  bool P(double p) { return U(0.0, 1.0) < p; }

 private:
  std::mt19937 rng_;
};

void Boundary(OccupancyGrid* g, double W, double H, double t) {
  FillRect(g, 0, 0, W, t);
  FillRect(g, 0, H - t, W, H);
  FillRect(g, 0, 0, t, H);
  FillRect(g, W - t, 0, W, H);
}

// Splits [a, b] into pieces of U(lo, hi); a last piece shorter than lo joins the one
// before it. Returns the boundaries a = x_0 < x_1 < ... < x_n = b.
std::vector<double> Split(Draw* d, double a, double b, double lo, double hi) {
  std::vector<double> x = {a};
  while (b - x.back() > hi) x.push_back(x.back() + d->U(lo, hi));
  if (x.size() > 1 && b - x.back() < lo) x.pop_back();
  x.push_back(b);
  return x;
}

struct Door {
  double x, y;  // centre
};

// ---- office -----------------------------------------------------------------------
OccupancyGrid Office(OccupancyGrid g, double W, double H, Draw* d) {
  const double outer = 0.2, t = 0.15;
  Boundary(&g, W, H, outer);
  const double wc = d->U(1.2, 2.5);
  const double ys = d->U(0.4, 0.6) * (H - wc);
  // Cross corridors, evenly spread with jitter.
  const int k = std::clamp(static_cast<int>(W / 14.0), 1, 3);
  std::vector<double> cx, cw;
  for (int j = 0; j < k; ++j) {
    const double w = d->U(1.2, 2.5);
    const double centre = W * (j + 1) / (k + 1) + d->U(-0.08, 0.08) * W / (k + 1);
    cx.push_back(centre - 0.5 * w);
    cw.push_back(w);
  }
  FillRect(&g, outer, ys - t, W - outer, ys);
  FillRect(&g, outer, ys + wc, W - outer, ys + wc + t);
  for (int j = 0; j < k; ++j) {
    FillRect(&g, cx[j] - t, outer, cx[j], H - outer);
    FillRect(&g, cx[j] + cw[j], outer, cx[j] + cw[j] + t, H - outer);
  }
  FillRect(&g, outer, ys, W - outer, ys + wc, Cell::kFree);
  for (int j = 0; j < k; ++j) FillRect(&g, cx[j], outer, cx[j] + cw[j], H - outer, Cell::kFree);

  // Blocks between the corridors; rooms along each block.
  std::vector<std::pair<double, double>> xs;  // block x-intervals
  double x0 = outer;
  for (int j = 0; j < k; ++j) {
    xs.push_back({x0, cx[j] - t});
    x0 = cx[j] + cw[j] + t;
  }
  xs.push_back({x0, W - outer});
  struct Room {
    double x0, y0, x1, y1;
    std::vector<Door> doors;
  };
  std::vector<Room> rooms;
  const auto door_in_horizontal_wall = [&](Room* r, double wall_y0, double wall_y1) {
    const double dw = d->U(0.8, 1.2);
    if (r->x1 - r->x0 < dw + 0.6) return;
    const double x = d->U(r->x0 + 0.3, r->x1 - 0.3 - dw);
    FillRect(&g, x, wall_y0, x + dw, wall_y1, Cell::kFree);
    r->doors.push_back({x + 0.5 * dw, 0.5 * (wall_y0 + wall_y1)});
  };
  const auto door_in_vertical_wall = [&](Room* r, double wall_x0, double wall_x1) {
    const double dw = d->U(0.8, 1.2);
    if (r->y1 - r->y0 < dw + 0.6) return;
    const double y = d->U(r->y0 + 0.3, r->y1 - 0.3 - dw);
    FillRect(&g, wall_x0, y, wall_x1, y + dw, Cell::kFree);
    r->doors.push_back({0.5 * (wall_x0 + wall_x1), y + 0.5 * dw});
  };
  for (int band = 0; band < 2; ++band) {
    const double by0 = band == 0 ? outer : ys + wc + t, by1 = band == 0 ? ys - t : H - outer;
    if (by1 - by0 < 2.0) continue;
    // Deep bands have a second row of rooms behind the first.
    const bool two_rows = by1 - by0 > 8.0;
    const double split =
        band == 0 ? by1 - d->U(0.45, 0.6) * (by1 - by0) : by0 + d->U(0.45, 0.6) * (by1 - by0);
    for (size_t b = 0; b < xs.size(); ++b) {
      const auto [bx0, bx1] = xs[b];
      if (bx1 - bx0 < 2.0) continue;
      const std::vector<double> walls = Split(d, bx0, bx1, 3.0, 6.0);
      for (size_t i = 0; i + 1 < walls.size(); ++i) {
        if (i > 0) FillRect(&g, walls[i] - 0.5 * t, by0, walls[i] + 0.5 * t, by1);
        const double rx0 = i > 0 ? walls[i] + 0.5 * t : walls[i];
        const double rx1 = i + 2 < walls.size() ? walls[i + 1] - 0.5 * t : walls[i + 1];
        // The front room touches the spine, the back room (if any) the outer wall.
        Room front{rx0,
                   two_rows && band == 1 ? by0 : (two_rows ? split + 0.5 * t : by0),
                   rx1,
                   two_rows && band == 1 ? split - 0.5 * t : by1,
                   {}};
        if (band == 0) {
          door_in_horizontal_wall(&front, by1, by1 + t);
        } else {
          door_in_horizontal_wall(&front, by0 - t, by0);
        }
        // Rooms next to a cross corridor sometimes open onto it as well.
        const bool left_corridor = i == 0 && b > 0,
                   right_corridor = i + 2 == walls.size() && b + 1 < xs.size();
        if (left_corridor && d->P(0.3)) door_in_vertical_wall(&front, rx0 - t, rx0);
        if (right_corridor && d->P(0.3)) door_in_vertical_wall(&front, rx1, rx1 + t);
        rooms.push_back(front);
        if (!two_rows) continue;
        FillRect(&g, rx0, split - 0.5 * t, rx1, split + 0.5 * t);
        Room back{
            rx0, band == 0 ? by0 : split + 0.5 * t, rx1, band == 0 ? split - 0.5 * t : by1, {}};
        door_in_horizontal_wall(&back, split - 0.5 * t, split + 0.5 * t);
        if (!back.doors.empty()) rooms.back().doors.push_back(back.doors.back());
        if (left_corridor && d->P(0.3)) door_in_vertical_wall(&back, rx0 - t, rx0);
        if (right_corridor && d->P(0.3)) door_in_vertical_wall(&back, rx1, rx1 + t);
        rooms.push_back(back);
      }
    }
  }
  // Furniture: desks and round tables, kept 1.3 m from every door of their room.
  for (const Room& r : rooms) {
    const int items = d->I(1, 3);
    for (int n = 0, tries = 0; n < items && tries < 30; ++tries) {
      const bool desk = d->P(0.6);
      const double len = desk ? d->U(1.2, 1.6) : 0.0, wid = desk ? d->U(0.6, 0.8) : 0.0;
      const double rad = desk ? 0.5 * std::hypot(len, wid) : d->U(0.3, 0.5);
      if (r.x1 - r.x0 < 2 * rad + 0.2 || r.y1 - r.y0 < 2 * rad + 0.2) break;
      const double x = d->U(r.x0 + rad + 0.1, r.x1 - rad - 0.1);
      const double y = d->U(r.y0 + rad + 0.1, r.y1 - rad - 0.1);
      bool near_door = false;
      for (const Door& dr : r.doors) near_door |= std::hypot(x - dr.x, y - dr.y) < 1.3 + rad;
      if (near_door) continue;
      if (desk) {
        FillRotatedRect(&g, x, y, len, wid, d->P(0.5) ? 0.0 : 0.5 * M_PI);
      } else {
        FillDisk(&g, x, y, rad);
      }
      ++n;
    }
  }
  return g;
}

// ---- maze ---------------------------------------------------------------------------
// Passage widths per column and row; scaled so that the walls and passages fill the map.
std::vector<double> Widths(Draw* d, double span, double t) {
  const int n = std::max(1, static_cast<int>((span - t) / (1.6 + t)));
  std::vector<double> w(n);
  double sum = 0.0;
  for (double& v : w) sum += (v = d->U(1.2, 2.0));
  const double scale = (span - (n + 1) * t) / sum;
  for (double& v : w) v *= scale;
  return w;
}

OccupancyGrid Maze(OccupancyGrid g, double W, double H, Draw* d) {
  const double t = 0.2;
  FillRect(&g, 0, 0, W, H);
  const std::vector<double> cw = Widths(d, W, t), rh = Widths(d, H, t);
  const int nc = static_cast<int>(cw.size()), nr = static_cast<int>(rh.size());
  std::vector<double> x0(nc), y0(nr);
  for (int i = 0; i < nc; ++i) x0[i] = (i == 0 ? t : x0[i - 1] + cw[i - 1] + t);
  for (int j = 0; j < nr; ++j) y0[j] = (j == 0 ? t : y0[j - 1] + rh[j - 1] + t);
  for (int i = 0; i < nc; ++i) {
    for (int j = 0; j < nr; ++j)
      FillRect(&g, x0[i], y0[j], x0[i] + cw[i], y0[j] + rh[j], Cell::kFree);
  }
  // Opens the wall between cell (i, j) and its neighbour in direction dir (0 +x, 1 +y).
  const auto open = [&](int i, int j, int dir) {
    if (dir == 0) {
      FillRect(&g, x0[i] + cw[i], y0[j], x0[i + 1], y0[j] + rh[j], Cell::kFree);
    } else {
      FillRect(&g, x0[i], y0[j] + rh[j], x0[i] + cw[i], y0[j + 1], Cell::kFree);
    }
  };
  // Depth-first maze from cell (0, 0) with an explicit stack.
  std::vector<char> seen(static_cast<size_t>(nc) * nr, 0);
  std::vector<std::pair<int, int>> stack = {{0, 0}};
  seen[0] = 1;
  const int di[4] = {1, 0, -1, 0}, dj[4] = {0, 1, 0, -1};
  while (!stack.empty()) {
    const auto [i, j] = stack.back();
    int options[4], n = 0;
    for (int k = 0; k < 4; ++k) {
      const int a = i + di[k], b = j + dj[k];
      if (a >= 0 && b >= 0 && a < nc && b < nr && !seen[static_cast<size_t>(b) * nc + a]) {
        options[n++] = k;
      }
    }
    if (n == 0) {
      stack.pop_back();
      continue;
    }
    const int k = options[d->I(0, n - 1)];
    const int a = i + di[k], b = j + dj[k];
    if (k == 0 || k == 1) {
      open(i, j, k);
    } else {
      open(a, b, k - 2);
    }
    seen[static_cast<size_t>(b) * nc + a] = 1;
    stack.push_back({a, b});
  }
  // Loops: a tenth of the inner walls removed.
  for (int i = 0; i < nc; ++i) {
    for (int j = 0; j < nr; ++j) {
      if (i + 1 < nc && d->P(0.1)) open(i, j, 0);
      if (j + 1 < nr && d->P(0.1)) open(i, j, 1);
    }
  }
  return g;
}

// ---- parking lot ------------------------------------------------------------------
OccupancyGrid Parking(OccupancyGrid g, double W, double H, Draw* d) {
  const double kerb = 0.3, stall_w = 2.4, stall_d = 4.8;
  Boundary(&g, W, H, kerb);
  const double left = kerb + d->U(3.5, 5.0), right = W - kerb - d->U(3.5, 5.0);
  const double fill = d->U(0.5, 0.9);
  const int stalls = static_cast<int>((right - left) / stall_w);
  // A row of stalls whose lower edge is at y.
  const auto row = [&](double y) {
    for (int s = 0; s < stalls; ++s) {
      if (!d->P(fill)) continue;
      const double sx = left + (s + 0.5) * stall_w;
      FillRotatedRect(&g, sx + d->U(-0.2, 0.2), y + 0.5 * stall_d + d->U(-0.2, 0.2), 4.2, 1.8,
                      0.5 * M_PI + d->U(-0.05, 0.05));
    }
  };
  // Along the bottom kerb a single row; then aisles between double rows (pillars on
  // their middle line); a single row along the top kerb where it fits.
  row(kerb);
  double y = kerb + stall_d + d->U(3.5, 5.0);
  while (y + 2 * stall_d + 3.5 <= H - kerb) {
    row(y);
    row(y + stall_d);
    for (int s = 0; s <= stalls; s += 3) {
      const double px = left + s * stall_w;
      FillRect(&g, px - 0.2, y + stall_d - 0.2, px + 0.2, y + stall_d + 0.2);
    }
    y += 2 * stall_d + d->U(3.5, 5.0);
  }
  if (y + stall_d <= H - kerb) row(H - kerb - stall_d);
  return g;
}

// ---- open field -------------------------------------------------------------------
OccupancyGrid Open(OccupancyGrid g, double W, double H, Draw* d) {
  Boundary(&g, W, H, 0.3);
  const int n = d->I(25, 70);
  for (int k = 0; k < n; ++k) {
    const double x = d->U(1.0, W - 1.0), y = d->U(1.0, H - 1.0);
    if (d->P(0.5)) {
      FillDisk(&g, x, y, d->U(0.2, 1.0));
    } else {
      FillRotatedRect(&g, x, y, d->U(0.4, 3.0), d->U(0.4, 1.5), d->U(0.0, M_PI));
    }
  }
  return g;
}

}  // namespace

std::string ToString(MapKind kind) {
  switch (kind) {
    case MapKind::kOffice:
      return "office";
    case MapKind::kMaze:
      return "maze";
    case MapKind::kParking:
      return "parking";
    case MapKind::kOpen:
      return "open";
  }
  return "?";
}

std::vector<MapKind> AllMapKinds() {
  return {MapKind::kOffice, MapKind::kMaze, MapKind::kParking, MapKind::kOpen};
}

std::optional<MapKind> ParseMapKind(const std::string& name) {
  for (MapKind k : AllMapKinds()) {
    if (ToString(k) == name) return k;
  }
  return std::nullopt;
}

OccupancyGrid ResampleMap(const OccupancyGrid& src, double cell_size_m, double resolution_m,
                          int max_width, int max_height) {
  if (!(cell_size_m > 0.0 && resolution_m > 0.0 && max_width > 0 && max_height > 0)) {
    throw std::invalid_argument("ResampleMap: sizes must be positive");
  }
  const double scale = cell_size_m / resolution_m;
  const long long w = std::min<long long>(max_width, std::llround(src.width() * scale));
  const long long h = std::min<long long>(max_height, std::llround(src.height() * scale));
  if (w * h > kMaxMapCells) throw std::invalid_argument("ResampleMap: too many cells");
  OccupancyGrid g(static_cast<int>(w), static_cast<int>(h), resolution_m, 0.0, 0.0);
  for (int r = 0; r < h; ++r) {
    const int sr = std::min(src.height() - 1, static_cast<int>((r + 0.5) / scale));
    for (int c = 0; c < w; ++c) {
      g.set({c, r}, src.at({std::min(src.width() - 1, static_cast<int>((c + 0.5) / scale)), sr}));
    }
  }
  return g;
}

OccupancyGrid GenerateMap(const GeneratedMapOptions& o) {
  if (!(o.resolution_m >= 0.01 && o.resolution_m <= 1.0)) {
    throw std::invalid_argument(
        fmt::format("map: resolution_m: {} is outside [0.01, 1] m", o.resolution_m));
  }
  const auto size = [](double v, double dflt, const char* key) {
    if (v == 0.0) return dflt;
    if (!(v >= 10.0 && v <= 500.0)) {
      throw std::invalid_argument(fmt::format("map: {}: {} is outside [10, 500] m", key, v));
    }
    return v;
  };
  const bool maze = o.kind == MapKind::kMaze, open = o.kind == MapKind::kOpen;
  const double W = size(o.width_m, maze ? 15.0 : 40.0, "width_m");
  const double H = size(o.height_m, maze ? 15.0 : open ? 40.0 : 30.0, "height_m");
  const long long w = std::llround(W / o.resolution_m), h = std::llround(H / o.resolution_m);
  if (w * h > kMaxMapCells) {
    throw std::invalid_argument(
        fmt::format("map: {} x {} cells exceed the limit of {} cells (resolution_m or size)", w, h,
                    kMaxMapCells));
  }
  OccupancyGrid g(static_cast<int>(w), static_cast<int>(h), o.resolution_m, 0.0, 0.0, Cell::kFree);
  Draw d(o.seed);
  switch (o.kind) {
    case MapKind::kOffice:
      return Office(std::move(g), W, H, &d);
    case MapKind::kMaze:
      return Maze(std::move(g), W, H, &d);
    case MapKind::kParking:
      return Parking(std::move(g), W, H, &d);
    case MapKind::kOpen:
      return Open(std::move(g), W, H, &d);
  }
  return g;
}

}  // namespace strnav::planning
