#include "strnav/vehicle/world.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace strnav::vehicle {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

void Require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("Scene: " + what);
}
bool Finite(double v) { return std::isfinite(v); }

// Clips [*t0, *t1] to the slab lo <= o + t d <= hi (Kay & Kajiya 1986).
inline bool Slab(double o, double d, double lo, double hi, double* t0, double* t1) {
  if (d == 0.0) return o >= lo && o <= hi;
  const double inv = 1.0 / d;
  double a = (lo - o) * inv, b = (hi - o) * inv;
  if (a > b) std::swap(a, b);
  if (a > *t0) *t0 = a;
  if (b < *t1) *t1 = b;
  return *t0 <= *t1;
}

// Solids: the first crossing at t >= 0 of the interval [t0, t1]; 0 when inside.
inline double Entry(double t0, double t1) {
  if (t1 < 0.0 || t0 > t1) return kInf;
  return t0 > 0.0 ? t0 : 0.0;
}

inline double Cross(double ax, double ay, double bx, double by) { return ax * by - ay * bx; }

// Even-odd crossing test (W. R. Franklin, "PNPOLY").
bool PointInPolygon(const std::vector<Eigen::Vector2d>& p, double x, double y) {
  bool inside = false;
  for (size_t i = 0, j = p.size() - 1; i < p.size(); j = i++) {
    if ((p[i].y() > y) != (p[j].y() > y) &&
        x < (p[j].x() - p[i].x()) * (y - p[i].y()) / (p[j].y() - p[i].y()) + p[i].x()) {
      inside = !inside;
    }
  }
  return inside;
}

// Ray against a box given by centre, half sizes and (cos, sin) of its yaw.
inline double HitBox(const Eigen::Vector3d& center, const Eigen::Vector3d& half, double c, double s,
                     const Eigen::Vector3d& o, const Eigen::Vector3d& d) {
  const double px = o.x() - center.x(), py = o.y() - center.y();
  double t0 = -kInf, t1 = kInf;
  if (!Slab(c * px + s * py, c * d.x() + s * d.y(), -half.x(), half.x(), &t0, &t1)) return kInf;
  if (!Slab(-s * px + c * py, -s * d.x() + c * d.y(), -half.y(), half.y(), &t0, &t1)) return kInf;
  if (!Slab(o.z() - center.z(), d.z(), -half.z(), half.z(), &t0, &t1)) return kInf;
  return Entry(t0, t1);
}

inline double HitCylinder(double cx, double cy, double r, double z0, double z1,
                          const Eigen::Vector3d& o, const Eigen::Vector3d& d) {
  const double px = o.x() - cx, py = o.y() - cy;
  const double a = d.x() * d.x() + d.y() * d.y();
  const double c = px * px + py * py - r * r;
  double t0 = -kInf, t1 = kInf;
  if (a < 1e-18) {
    if (c > 0.0) return kInf;
  } else {
    // |p + t d_xy|^2 = r^2:  a t^2 + 2 b t + c = 0.
    const double b = px * d.x() + py * d.y();
    const double disc = b * b - a * c;
    if (disc < 0.0) return kInf;
    const double sq = std::sqrt(disc);
    t0 = (-b - sq) / a;
    t1 = (-b + sq) / a;
  }
  if (!Slab(o.z(), d.z(), z0, z1, &t0, &t1)) return kInf;
  return Entry(t0, t1);
}

double HitPrism(const std::vector<Eigen::Vector2d>& p, double z0, double z1,
                const Eigen::Vector3d& o, const Eigen::Vector3d& d) {
  if (o.z() >= z0 && o.z() <= z1 && PointInPolygon(p, o.x(), o.y())) return 0.0;
  double best = kInf;
  // Side faces: o + t d = a + s e  =>  t = (w x e) / (d x e), s = (w x d) / (d x e), w = a - o.
  for (size_t i = 0, j = p.size() - 1; i < p.size(); j = i++) {
    const double ex = p[i].x() - p[j].x(), ey = p[i].y() - p[j].y();
    const double den = Cross(d.x(), d.y(), ex, ey);
    if (std::abs(den) < 1e-300) continue;
    const double wx = p[j].x() - o.x(), wy = p[j].y() - o.y();
    const double t = Cross(wx, wy, ex, ey) / den, s = Cross(wx, wy, d.x(), d.y()) / den;
    if (s < 0.0 || s > 1.0 || t < 0.0 || t >= best) continue;
    const double z = o.z() + t * d.z();
    if (z >= z0 && z <= z1) best = t;
  }
  // Caps.
  if (d.z() != 0.0) {
    for (const double zc : {z0, z1}) {
      const double t = (zc - o.z()) / d.z();
      if (t >= 0.0 && t < best && PointInPolygon(p, o.x() + t * d.x(), o.y() + t * d.y())) best = t;
    }
  }
  return best;
}

// One step of a 2D DDA walk (Amanatides & Woo 1987) in cell units.
struct Walk {
  int i, j, step_i, step_j;
  double t_max_i, t_max_j, t_delta_i, t_delta_j;
  // Starts at parameter t, where the ray is at (u, v) + t (du, dv), in cell (i, j).
  void Init(double t, double u, double v, double du, double dv, int i0, int j0) {
    i = i0;
    j = j0;
    const double cu = u + t * du, cv = v + t * dv;
    step_i = du > 0 ? 1 : -1;
    step_j = dv > 0 ? 1 : -1;
    t_delta_i = du != 0.0 ? 1.0 / std::abs(du) : kInf;
    t_delta_j = dv != 0.0 ? 1.0 / std::abs(dv) : kInf;
    t_max_i = du > 0 ? t + (i + 1 - cu) / du : du < 0 ? t + (i - cu) / du : kInf;
    t_max_j = dv > 0 ? t + (j + 1 - cv) / dv : dv < 0 ? t + (j - cv) / dv : kInf;
  }
  double Exit() const { return std::min(t_max_i, t_max_j); }
  // Advances to the next cell; returns its entry parameter.
  double Next() {
    if (t_max_i < t_max_j) {
      i += step_i;
      const double t = t_max_i;
      t_max_i += t_delta_i;
      return t;
    }
    j += step_j;
    const double t = t_max_j;
    t_max_j += t_delta_j;
    return t;
  }
};

inline int ClampCell(double x, int n) {
  const double f = std::floor(x);
  return f < 0 ? 0 : f >= n ? n - 1 : static_cast<int>(f);
}

// The first t in [t_enter, t_exit] at which the ray's height is within [0, h]: the
// column of an occupied cell (its side face, top or bottom).
inline double ColumnHit(double oz, double dz, double h, double t_enter, double t_exit) {
  const double z = oz + t_enter * dz;
  if (z >= 0.0 && z <= h) return t_enter;
  double t = kInf;
  if (z > h && dz < 0.0) t = (h - oz) / dz;
  if (z < 0.0 && dz > 0.0) t = -oz / dz;
  return t <= t_exit ? t : kInf;
}

// Chebyshev (chessboard) distance transform in two raster scans (Rosenfeld & Pfaltz
// 1966): 0 on occupied cells, else the distance in cells to the nearest one (65535 at
// most, also when there is none).
std::vector<std::uint16_t> ChebyshevDistance(const std::vector<bool>& occupied, int w, int h) {
  std::vector<int> d(occupied.size());
  for (size_t k = 0; k < d.size(); ++k) d[k] = occupied[k] ? 0 : 65535;
  auto at = [&](int i, int j) { return d[static_cast<size_t>(j) * w + i]; };
  for (int j = 0; j < h; ++j) {
    for (int i = 0; i < w; ++i) {
      int& v = d[static_cast<size_t>(j) * w + i];
      if (i > 0) v = std::min(v, at(i - 1, j) + 1);
      if (j > 0) {
        v = std::min(v, at(i, j - 1) + 1);
        if (i > 0) v = std::min(v, at(i - 1, j - 1) + 1);
        if (i + 1 < w) v = std::min(v, at(i + 1, j - 1) + 1);
      }
    }
  }
  for (int j = h - 1; j >= 0; --j) {
    for (int i = w - 1; i >= 0; --i) {
      int& v = d[static_cast<size_t>(j) * w + i];
      if (i + 1 < w) v = std::min(v, at(i + 1, j) + 1);
      if (j + 1 < h) {
        v = std::min(v, at(i, j + 1) + 1);
        if (i + 1 < w) v = std::min(v, at(i + 1, j + 1) + 1);
        if (i > 0) v = std::min(v, at(i - 1, j + 1) + 1);
      }
    }
  }
  std::vector<std::uint16_t> out(d.size());
  for (size_t k = 0; k < d.size(); ++k) out[k] = static_cast<std::uint16_t>(std::min(d[k], 65535));
  return out;
}

// Walks the cells of a w x h grid that the ray (u, v) + t (du, dv) crosses for t in
// [t0, t1] (cell units), calling visit(cell index, t_enter, t_exit) on each occupied
// cell (distance 0) until it returns true. A free cell at Chebyshev distance k + 1 has
// only free cells within k: the walk jumps to the exit of that square. After a jump
// the cell is found again by floor(); rounding may put it one cell back, which is
// free too, and every jump or step moves on by at least one cell.
template <typename Visit>
void WalkSkipping(double u, double v, double du, double dv, double t0, double t1, int w, int h,
                  const std::vector<std::uint16_t>& distance, Visit&& visit) {
  double t = t0;
  Walk walk;
  while (t <= t1) {
    walk.Init(t, u, v, du, dv, ClampCell(u + t * du, w), ClampCell(v + t * dv, h));
    double t_enter = t;
    for (;;) {
      const size_t idx = static_cast<size_t>(walk.j) * w + walk.i;
      const int dist = distance[idx];
      if (dist == 0) {
        if (visit(idx, t_enter, walk.Exit())) return;
      } else if (dist >= 2) {
        const int k = dist - 1;
        const double tu = du > 0   ? (walk.i + k + 1 - u) / du
                          : du < 0 ? (walk.i - k - u) / du
                                   : kInf;
        const double tv = dv > 0   ? (walk.j + k + 1 - v) / dv
                          : dv < 0 ? (walk.j - k - v) / dv
                                   : kInf;
        t = std::max(std::min(tu, tv), t_enter);
        break;
      }
      t_enter = walk.Next();
      if (t_enter > t1 || walk.i < 0 || walk.j < 0 || walk.i >= w || walk.j >= h) return;
    }
  }
}

inline void Keep(double t, HitKind kind, int index, float reflectivity, RayHit* best) {
  if (t < best->range_m) *best = {t, kind, index, reflectivity};
}

}  // namespace

// ---- construction -----------------------------------------------------------------

int Scene::Register(Kind kind, int slot, double z_max) {
  kinds_.push_back(kind);
  slot_.push_back(slot);
  objects_z_max_ = std::max(objects_z_max_, z_max);
  RebuildGrid();
  return num_objects() - 1;
}

int Scene::AddBox(const Box& b) {
  Require(b.center_m.allFinite() && Finite(b.yaw_rad), "box centre and yaw must be finite");
  Require(b.size_m.allFinite() && (b.size_m.array() > 0).all(), "box size_m must be > 0");
  Require(b.reflectivity >= 0 && b.reflectivity <= 1, "reflectivity must be in [0, 1]");
  boxes_.push_back({b.center_m, 0.5 * b.size_m, std::cos(b.yaw_rad), std::sin(b.yaw_rad),
                    static_cast<float>(b.reflectivity)});
  return Register(Kind::kBox, static_cast<int>(boxes_.size()) - 1,
                  b.center_m.z() + 0.5 * b.size_m.z());
}

int Scene::AddCylinder(const Cylinder& c) {
  Require(Finite(c.x_m) && Finite(c.y_m) && Finite(c.z_min_m), "cylinder centre must be finite");
  Require(c.radius_m > 0 && Finite(c.radius_m), "cylinder radius_m must be > 0");
  Require(c.height_m > 0 && Finite(c.height_m), "cylinder height_m must be > 0");
  Require(c.reflectivity >= 0 && c.reflectivity <= 1, "reflectivity must be in [0, 1]");
  cylinders_.push_back(c);
  return Register(Kind::kCylinder, static_cast<int>(cylinders_.size()) - 1, c.z_min_m + c.height_m);
}

int Scene::AddPolygon(const ExtrudedPolygon& p) {
  Require(p.points_m.size() >= 3, "polygon needs >= 3 points");
  for (const auto& q : p.points_m) Require(q.allFinite(), "polygon points must be finite");
  Require(p.height_m > 0 && Finite(p.height_m) && Finite(p.z_min_m),
          "polygon height_m must be > 0");
  Require(p.reflectivity >= 0 && p.reflectivity <= 1, "reflectivity must be in [0, 1]");
  polygons_.push_back(
      {p.points_m, p.z_min_m, p.z_min_m + p.height_m, static_cast<float>(p.reflectivity)});
  return Register(Kind::kPolygon, static_cast<int>(polygons_.size()) - 1, p.z_min_m + p.height_m);
}

void Scene::SetRaster(const RasterColumns& r) {
  Require(r.width > 0 && r.height > 0, "raster width and height must be > 0");
  Require(r.occupied.size() == static_cast<size_t>(r.width) * static_cast<size_t>(r.height),
          "raster occupied must have width * height entries");
  Require(r.resolution_m > 0 && Finite(r.resolution_m), "raster resolution_m must be > 0");
  Require(Finite(r.origin_x_m) && Finite(r.origin_y_m) && Finite(r.origin_yaw_rad),
          "raster origin must be finite");
  Require(r.height_m > 0 && Finite(r.height_m), "raster height_m must be > 0");
  raster_ = r;
  raster_c_ = std::cos(r.origin_yaw_rad);
  raster_s_ = std::sin(r.origin_yaw_rad);
  std::vector<bool> occupied(r.occupied.size());
  for (size_t k = 0; k < occupied.size(); ++k) occupied[k] = r.occupied[k] != 0;
  raster_distance_ = ChebyshevDistance(occupied, r.width, r.height);
}

namespace {

// Validates a motion; the path length at each waypoint (closed if it loops) for
// kWaypoints, else empty.
std::vector<double> MotionArcLengths(const AgentMotion& m) {
  Require(m.start_m.allFinite() && m.velocity_mps.allFinite(), "agent motion must be finite");
  std::vector<double> cumulative;
  if (m.kind == AgentMotion::Kind::kWaypoints) {
    Require(m.waypoints_m.size() >= 2, "agent waypoints need >= 2 points");
    Require(m.speed_mps > 0 && Finite(m.speed_mps), "agent speed_mps must be > 0");
    double s = 0.0;
    cumulative.push_back(0.0);
    const size_t n = m.waypoints_m.size();
    for (size_t k = 1; k < n + (m.loop ? 1 : 0); ++k) {
      Require(m.waypoints_m[k % n].allFinite(), "agent waypoints must be finite");
      s += (m.waypoints_m[k % n] - m.waypoints_m[k - 1]).norm();
      cumulative.push_back(s);
    }
    Require(s > 0.0, "agent waypoints must not all coincide");
  }
  return cumulative;
}

}  // namespace

int Scene::AddAgent(const MovingObstacle& a) {
  if (a.shape == MovingObstacle::Shape::kCylinder) {
    Require(a.cylinder.radius_m > 0 && a.cylinder.height_m > 0,
            "agent radius_m and height_m must be > 0");
  } else {
    Require((a.box.size_m.array() > 0).all(), "agent size_m must be > 0");
  }
  AgentData data{a, MotionArcLengths(a.motion), std::cos(a.box.yaw_rad), std::sin(a.box.yaw_rad),
                 a.shape == MovingObstacle::Shape::kCylinder
                     ? a.cylinder.radius_m
                     : 0.5 * std::hypot(a.box.size_m.x(), a.box.size_m.y())};
  agents_.push_back(std::move(data));
  return num_agents() - 1;
}

void Scene::SetAgentMotion(int id, const AgentMotion& motion) {
  if (id < 0 || id >= num_agents()) {
    throw std::out_of_range("Scene::SetAgentMotion: no agent " + std::to_string(id));
  }
  std::vector<double> cumulative = MotionArcLengths(motion);
  agents_[id].agent.motion = motion;
  agents_[id].cumulative_m = std::move(cumulative);
}

void Scene::FootprintBounds(int id, double* x0, double* y0, double* x1, double* y1) const {
  const int k = slot_[id];
  switch (kinds_[id]) {
    case Kind::kBox: {
      const BoxData& b = boxes_[k];
      const double ex = std::abs(b.c) * b.half.x() + std::abs(b.s) * b.half.y();
      const double ey = std::abs(b.s) * b.half.x() + std::abs(b.c) * b.half.y();
      *x0 = b.center.x() - ex, *x1 = b.center.x() + ex;
      *y0 = b.center.y() - ey, *y1 = b.center.y() + ey;
      return;
    }
    case Kind::kCylinder: {
      const Cylinder& c = cylinders_[k];
      *x0 = c.x_m - c.radius_m, *x1 = c.x_m + c.radius_m;
      *y0 = c.y_m - c.radius_m, *y1 = c.y_m + c.radius_m;
      return;
    }
    case Kind::kPolygon: {
      *x0 = *y0 = kInf;
      *x1 = *y1 = -kInf;
      for (const auto& p : polygons_[k].points) {
        *x0 = std::min(*x0, p.x()), *x1 = std::max(*x1, p.x());
        *y0 = std::min(*y0, p.y()), *y1 = std::max(*y1, p.y());
      }
      return;
    }
  }
}

void Scene::RebuildGrid() {
  const int n = num_objects();
  double x0 = kInf, y0 = kInf, x1 = -kInf, y1 = -kInf;
  std::vector<Eigen::Vector4d> bounds(n);
  for (int id = 0; id < n; ++id) {
    FootprintBounds(id, &bounds[id][0], &bounds[id][1], &bounds[id][2], &bounds[id][3]);
    x0 = std::min(x0, bounds[id][0]), y0 = std::min(y0, bounds[id][1]);
    x1 = std::max(x1, bounds[id][2]), y1 = std::max(y1, bounds[id][3]);
  }
  grid_cell_ = std::max(options_.grid_cell_m, 1e-3);
  // At most ~4 million cells, and at most 4096 along either side (a long thin scene).
  grid_cell_ = std::max(grid_cell_, std::sqrt((x1 - x0) * (y1 - y0) / 4e6));
  grid_cell_ = std::max(grid_cell_, std::max(x1 - x0, y1 - y0) / 4096.0);
  grid_x0_ = x0;
  grid_y0_ = y0;
  grid_w_ = std::max(1, static_cast<int>(std::ceil((x1 - x0) / grid_cell_)));
  grid_h_ = std::max(1, static_cast<int>(std::ceil((y1 - y0) / grid_cell_)));
  cell_start_.assign(static_cast<size_t>(grid_w_) * grid_h_ + 1, 0);
  auto cells = [&](int id, auto&& visit) {
    const int i0 = ClampCell((bounds[id][0] - x0) / grid_cell_, grid_w_);
    const int i1 = ClampCell((bounds[id][2] - x0) / grid_cell_, grid_w_);
    const int j0 = ClampCell((bounds[id][1] - y0) / grid_cell_, grid_h_);
    const int j1 = ClampCell((bounds[id][3] - y0) / grid_cell_, grid_h_);
    for (int j = j0; j <= j1; ++j) {
      for (int i = i0; i <= i1; ++i) visit(static_cast<size_t>(j) * grid_w_ + i);
    }
  };
  for (int id = 0; id < n; ++id) cells(id, [&](size_t c) { ++cell_start_[c + 1]; });
  for (size_t c = 1; c < cell_start_.size(); ++c) cell_start_[c] += cell_start_[c - 1];
  cell_items_.assign(cell_start_.back(), 0);
  std::vector<int> fill(cell_start_.begin(), cell_start_.end() - 1);
  for (int id = 0; id < n; ++id) cells(id, [&](size_t c) { cell_items_[fill[c]++] = id; });
  std::vector<bool> occupied(fill.size());
  for (size_t c = 0; c < occupied.size(); ++c) occupied[c] = cell_start_[c + 1] > cell_start_[c];
  grid_distance_ = ChebyshevDistance(occupied, grid_w_, grid_h_);
}

// ---- queries ----------------------------------------------------------------------

Eigen::Vector2d Scene::AgentPosition(int id, double t) const {
  const AgentData& a = agents_[id];
  const AgentMotion& m = a.agent.motion;
  if (m.kind == AgentMotion::Kind::kConstantVelocity) return m.start_m + m.velocity_mps * t;
  const double total = a.cumulative_m.back();
  double s = std::max(0.0, m.speed_mps * t);
  if (m.loop) {
    s = std::fmod(s, total);
  } else if (s >= total) {
    return m.waypoints_m.back();
  }
  // Segment k runs from cumulative_m[k] to cumulative_m[k + 1].
  const auto it = std::upper_bound(a.cumulative_m.begin(), a.cumulative_m.end(), s);
  const size_t k = static_cast<size_t>(it - a.cumulative_m.begin()) - 1;
  const size_t n = m.waypoints_m.size();
  const double len = a.cumulative_m[k + 1] - a.cumulative_m[k];
  const double alpha = len > 0 ? (s - a.cumulative_m[k]) / len : 0.0;
  return (1.0 - alpha) * m.waypoints_m[k % n] + alpha * m.waypoints_m[(k + 1) % n];
}

double Scene::HitObject(int id, const Eigen::Vector3d& o, const Eigen::Vector3d& d) const {
  const int k = slot_[id];
  switch (kinds_[id]) {
    case Kind::kBox: {
      const BoxData& b = boxes_[k];
      return HitBox(b.center, b.half, b.c, b.s, o, d);
    }
    case Kind::kCylinder: {
      const Cylinder& c = cylinders_[k];
      return HitCylinder(c.x_m, c.y_m, c.radius_m, c.z_min_m, c.z_min_m + c.height_m, o, d);
    }
    case Kind::kPolygon: {
      const PolygonData& p = polygons_[k];
      return HitPrism(p.points, p.z_min, p.z_max, o, d);
    }
  }
  return kInf;
}

double Scene::HitAgent(int id, const Eigen::Vector3d& o, const Eigen::Vector3d& d,
                       const Eigen::Vector2d& p) const {
  const MovingObstacle& a = agents_[id].agent;
  if (a.shape == MovingObstacle::Shape::kCylinder) {
    const Cylinder& c = a.cylinder;
    return HitCylinder(p.x(), p.y(), c.radius_m, c.z_min_m, c.z_min_m + c.height_m, o, d);
  }
  const Box& b = a.box;
  return HitBox(Eigen::Vector3d(p.x(), p.y(), b.center_m.z()), 0.5 * b.size_m, agents_[id].c,
                agents_[id].s, o, d);
}

void Scene::AgentPositions(double t_s, AgentSnapshot* out) const {
  out->positions_m.resize(agents_.size());
  for (int k = 0; k < num_agents(); ++k) out->positions_m[k] = AgentPosition(k, t_s);
}

namespace {
float AgentReflectivity(const MovingObstacle& a) {
  return static_cast<float>(a.shape == MovingObstacle::Shape::kCylinder ? a.cylinder.reflectivity
                                                                        : a.box.reflectivity);
}
}  // namespace

void Scene::CastGround(const Eigen::Vector3d& o, const Eigen::Vector3d& d, RayHit* best) const {
  if (!options_.ground) return;
  const float refl = static_cast<float>(options_.ground_reflectivity);
  if (o.z() < 0.0) {
    Keep(0.0, HitKind::kGround, -1, refl, best);
  } else if (d.z() < 0.0) {
    Keep(-o.z() / d.z(), HitKind::kGround, -1, refl, best);
  }
}

template <typename Position>
void Scene::CastAgents(const Eigen::Vector3d& o, const Eigen::Vector3d& d, Position&& position,
                       RayHit* best) const {
  for (int k = 0; k < num_agents(); ++k) {
    Keep(HitAgent(k, o, d, position(k)), HitKind::kAgent, k, AgentReflectivity(agents_[k].agent),
         best);
  }
}

float Scene::ObjectReflectivity(int id) const {
  const int s = slot_[id];
  switch (kinds_[id]) {
    case Kind::kBox:
      return boxes_[s].reflectivity;
    case Kind::kPolygon:
      return polygons_[s].reflectivity;
    case Kind::kCylinder:
      break;
  }
  return static_cast<float>(cylinders_[s].reflectivity);
}

void Scene::CastObjects(const Eigen::Vector3d& o, const Eigen::Vector3d& d, RayHit* best) const {
  if (kinds_.empty() || (o.z() > objects_z_max_ && d.z() >= 0.0)) return;
  double t0 = 0.0, t1 = best->range_m;
  const double u = (o.x() - grid_x0_) / grid_cell_, v = (o.y() - grid_y0_) / grid_cell_;
  const double du = d.x() / grid_cell_, dv = d.y() / grid_cell_;
  if (!Slab(u, du, 0.0, grid_w_, &t0, &t1) || !Slab(v, dv, 0.0, grid_h_, &t0, &t1)) return;
  if (d.z() > 0.0) t1 = std::min(t1, (objects_z_max_ - o.z()) / d.z());
  WalkSkipping(u, v, du, dv, t0, t1, grid_w_, grid_h_, grid_distance_,
               [&](size_t c, double, double t_exit) {
                 for (int k = cell_start_[c]; k < cell_start_[c + 1]; ++k) {
                   const int id = cell_items_[k];
                   Keep(HitObject(id, o, d), HitKind::kObject, id, ObjectReflectivity(id), best);
                 }
                 // Every object the ray meets before this cell's exit is in a cell seen.
                 return best->range_m <= t_exit;
               });
}

void Scene::RasterRay(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double* u, double* v,
                      double* du, double* dv) const {
  const RasterColumns& r = raster_;
  const double px = o.x() - r.origin_x_m, py = o.y() - r.origin_y_m, inv = 1.0 / r.resolution_m;
  *u = (raster_c_ * px + raster_s_ * py) * inv;
  *v = (-raster_s_ * px + raster_c_ * py) * inv;
  *du = (raster_c_ * d.x() + raster_s_ * d.y()) * inv;
  *dv = (-raster_s_ * d.x() + raster_c_ * d.y()) * inv;
}

void Scene::CastRaster(const Eigen::Vector3d& o, const Eigen::Vector3d& d, RayHit* best) const {
  const RasterColumns& r = raster_;
  if (r.width == 0 || (o.z() > r.height_m && d.z() >= 0.0)) return;
  double u, v, du, dv;
  RasterRay(o, d, &u, &v, &du, &dv);
  double t0 = 0.0, t1 = best->range_m;
  if (!Slab(u, du, 0.0, r.width, &t0, &t1) || !Slab(v, dv, 0.0, r.height, &t0, &t1)) return;
  if (d.z() > 0.0) t1 = std::min(t1, (r.height_m - o.z()) / d.z());
  const float refl = static_cast<float>(r.reflectivity);
  WalkSkipping(u, v, du, dv, t0, t1, r.width, r.height, raster_distance_,
               [&](size_t idx, double t_enter, double t_exit) {
                 const double hit = ColumnHit(o.z(), d.z(), r.height_m, t_enter, t_exit);
                 if (hit == kInf) return false;
                 Keep(hit, HitKind::kColumn, static_cast<int>(idx), refl, best);
                 return true;  // the first column met is the raster's hit
               });
}

template <typename Position>
RayHit Scene::CastWith(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double max_range_m,
                       Position&& position) const {
  RayHit best;
  best.range_m = std::nextafter(max_range_m, kInf);
  CastGround(o, d, &best);
  CastAgents(o, d, position, &best);
  CastRaster(o, d, &best);
  CastObjects(o, d, &best);
  if (best.kind == HitKind::kNone) best.range_m = kNoHit;
  return best;
}

RayHit Scene::Cast(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double max_range_m,
                   double t_s) const {
  return CastWith(o, d, max_range_m, [&](int k) { return AgentPosition(k, t_s); });
}

RayHit Scene::Cast(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double max_range_m,
                   const AgentSnapshot& agents) const {
  return CastWith(o, d, max_range_m, [&](int k) { return agents.positions_m[k]; });
}

// ---- fans of rays sharing a horizontal direction -----------------------------------

struct Scene::Fan {
  Eigen::Vector3d origin;
  const Eigen::Vector3d* dirs;
  int n;
  Eigen::Vector2d h;       // the shared horizontal unit direction
  double h_norm[kMaxFan];  // |d_xy| of each ray: s = t |d_xy|
  double slope[kMaxFan];   // dz / |d_xy|: height gained per metre of s
};

void Scene::CastFan(const Eigen::Vector3d& o, const Eigen::Vector3d* dirs, int n,
                    double max_range_m, const AgentSnapshot& agents, RayHit* hits) const {
  Fan fan{o, dirs, n, Eigen::Vector2d::Zero(), {}, {}};
  bool ok = n <= kMaxFan;
  for (int k = 0; ok && k < n; ++k) {
    const double hn = std::sqrt(dirs[k].x() * dirs[k].x() + dirs[k].y() * dirs[k].y());
    ok = hn > 1e-6;
    if (!ok) break;
    const Eigen::Vector2d hk(dirs[k].x() / hn, dirs[k].y() / hn);
    if (k == 0) fan.h = hk;
    ok = std::abs(Cross(fan.h.x(), fan.h.y(), hk.x(), hk.y())) < 1e-12 && fan.h.dot(hk) > 0;
    fan.h_norm[k] = hn;
    fan.slope[k] = dirs[k].z() / hn;
  }
  if (!ok) {
    for (int k = 0; k < n; ++k) hits[k] = Cast(o, dirs[k], max_range_m, agents);
    return;
  }
  // Agents whose footprint circle the shared horizontal half-line misses cannot be hit
  // by any ray of the fan.
  int near[kMaxFan];
  int num_near = 0;
  const bool all_agents = num_agents() > kMaxFan;
  for (int a = 0; a < num_agents() && !all_agents; ++a) {
    const Eigen::Vector2d p = agents.positions_m[a] - o.head<2>();
    const double reach = agents_[a].reach_m;
    if (std::abs(Cross(fan.h.x(), fan.h.y(), p.x(), p.y())) <= reach && fan.h.dot(p) >= -reach) {
      near[num_near++] = a;
    }
  }
  for (int k = 0; k < n; ++k) {
    RayHit& best = hits[k];
    best = RayHit{};
    best.range_m = std::nextafter(max_range_m, kInf);
    CastGround(o, dirs[k], &best);
    if (all_agents) {
      CastAgents(
          o, dirs[k], [&](int a) { return agents.positions_m[a]; }, &best);
      continue;
    }
    for (int i = 0; i < num_near; ++i) {
      const int a = near[i];
      Keep(HitAgent(a, o, dirs[k], agents.positions_m[a]), HitKind::kAgent, a,
           AgentReflectivity(agents_[a].agent), &best);
    }
  }
  FanRaster(fan, hits);
  FanObjects(fan, hits);
  for (int k = 0; k < n; ++k) {
    if (hits[k].kind == HitKind::kNone) hits[k].range_m = kNoHit;
  }
}

void Scene::FanRaster(const Fan& f, RayHit* hits) const {
  const RasterColumns& r = raster_;
  if (r.width == 0) return;
  // Per ray: how far (in s) it can still meet a column first.
  double limit[kMaxFan];
  double s1 = 0.0;
  for (int k = 0; k < f.n; ++k) {
    limit[k] = hits[k].range_m * f.h_norm[k];
    if (f.slope[k] > 0.0) limit[k] = std::min(limit[k], (r.height_m - f.origin.z()) / f.slope[k]);
    if (f.origin.z() > r.height_m && f.slope[k] >= 0.0) limit[k] = -1.0;
    s1 = std::max(s1, limit[k]);
  }
  double u, v, du, dv;
  RasterRay(f.origin, Eigen::Vector3d(f.h.x(), f.h.y(), 0.0), &u, &v, &du, &dv);
  double s0 = 0.0;
  if (!Slab(u, du, 0.0, r.width, &s0, &s1) || !Slab(v, dv, 0.0, r.height, &s0, &s1)) return;
  const float refl = static_cast<float>(r.reflectivity);
  WalkSkipping(u, v, du, dv, s0, s1, r.width, r.height, raster_distance_,
               [&](size_t idx, double s_enter, double s_exit) {
                 bool open = false;
                 for (int k = 0; k < f.n; ++k) {
                   if (limit[k] < s_enter) continue;
                   const double s =
                       ColumnHit(f.origin.z(), f.slope[k], r.height_m, s_enter, s_exit);
                   if (s < kInf) {
                     Keep(s / f.h_norm[k], HitKind::kColumn, static_cast<int>(idx), refl, &hits[k]);
                     limit[k] = -1.0;  // its first column
                   } else {
                     open = open || limit[k] > s_exit;
                   }
                 }
                 return !open;
               });
}

void Scene::FanObjects(const Fan& f, RayHit* hits) const {
  if (kinds_.empty()) return;
  double s1 = 0.0;
  double limit[kMaxFan];
  for (int k = 0; k < f.n; ++k) {
    limit[k] = hits[k].range_m * f.h_norm[k];
    if (f.slope[k] > 0.0) {
      limit[k] = std::min(limit[k], (objects_z_max_ - f.origin.z()) / f.slope[k]);
    }
    if (f.origin.z() > objects_z_max_ && f.slope[k] >= 0.0) limit[k] = -1.0;
    s1 = std::max(s1, limit[k]);
  }
  const double u = (f.origin.x() - grid_x0_) / grid_cell_;
  const double v = (f.origin.y() - grid_y0_) / grid_cell_;
  const double du = f.h.x() / grid_cell_, dv = f.h.y() / grid_cell_;
  double s0 = 0.0;
  if (!Slab(u, du, 0.0, grid_w_, &s0, &s1) || !Slab(v, dv, 0.0, grid_h_, &s0, &s1)) return;
  WalkSkipping(u, v, du, dv, s0, s1, grid_w_, grid_h_, grid_distance_,
               [&](size_t c, double s_enter, double s_exit) {
                 bool open = false;
                 for (int k = 0; k < f.n; ++k) {
                   if (limit[k] < s_enter) continue;
                   for (int i = cell_start_[c]; i < cell_start_[c + 1]; ++i) {
                     const int id = cell_items_[i];
                     Keep(HitObject(id, f.origin, f.dirs[k]), HitKind::kObject, id,
                          ObjectReflectivity(id), &hits[k]);
                   }
                   limit[k] = std::min(limit[k], hits[k].range_m * f.h_norm[k]);
                   // Done once its hit is before this cell's exit (as in CastObjects).
                   open = open || limit[k] > s_exit;
                 }
                 return !open;
               });
}

RayHit Scene::CastBruteForce(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double max_range_m,
                             double t_s) const {
  RayHit best;
  best.range_m = std::nextafter(max_range_m, kInf);
  CastGround(o, d, &best);
  CastAgents(
      o, d, [&](int k) { return AgentPosition(k, t_s); }, &best);
  // Same order as Cast (ties keep the first).
  const RasterColumns& r = raster_;
  if (r.width > 0) {
    double u, v, du, dv;
    RasterRay(o, d, &u, &v, &du, &dv);
    for (int j = 0; j < r.height; ++j) {
      for (int i = 0; i < r.width; ++i) {
        const size_t idx = static_cast<size_t>(j) * r.width + i;
        if (!r.occupied[idx]) continue;
        double t0 = -kInf, t1 = kInf;
        if (Slab(u, du, i, i + 1, &t0, &t1) && Slab(v, dv, j, j + 1, &t0, &t1) &&
            Slab(o.z(), d.z(), 0.0, r.height_m, &t0, &t1)) {
          Keep(Entry(t0, t1), HitKind::kColumn, static_cast<int>(idx),
               static_cast<float>(r.reflectivity), &best);
        }
      }
    }
  }
  for (int id = 0; id < num_objects(); ++id) {
    const double t = HitObject(id, o, d);
    if (t < best.range_m) best = {t, HitKind::kObject, id, ObjectReflectivity(id)};
  }
  if (best.kind == HitKind::kNone) best.range_m = kNoHit;
  return best;
}

}  // namespace strnav::vehicle
