#include "strnav/planning/hybrid_astar.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <limits>
#include <queue>
#include <stdexcept>

#include <fmt/format.h>

#include "strnav/planning/inflation.h"
#include "strnav/planning/reeds_shepp.h"

namespace strnav::planning {
namespace {

using vehicle::Pose2;
constexpr double kInf = std::numeric_limits<double>::infinity();

double WrapAngle(double a) { return std::remainder(a, 2.0 * M_PI); }

struct Node {
  Pose2 pose;
  double g = 0.0;
  int parent = -1;
  bool reverse = false;
  double steer = 0.0;   // of the primitive that led here
  double length = 0.0;  // of that primitive (shorter when it reached the goal)
  int shot = -1;        // the Reeds-Shepp path that led here (index into shots), or -1
};

// The lattice bin of a pose.
struct Binning {
  double xy, yaw_bins;
  long long Key(const Pose2& q) const {
    const long long ix = static_cast<long long>(std::floor(q.x_m / xy));
    const long long iy = static_cast<long long>(std::floor(q.y_m / xy));
    long long iyaw =
        static_cast<long long>(std::floor((WrapAngle(q.yaw_rad) + M_PI) / (2.0 * M_PI) * yaw_bins));
    iyaw = std::min<long long>(iyaw, static_cast<long long>(yaw_bins) - 1);
    return ((ix & 0xfffffLL) << 40) | ((iy & 0xfffffLL) << 20) | iyaw;
  }
};

// The set of expanded bins: open addressing with linear probing on the bin keys
// (std::unordered_set's node allocation and bucket walk took a sixth of the search).
// Written here: no package of the dependencies offers a flat hash set.
class BinSet {
 public:
  BinSet() : slots_(1 << 12, kEmpty) {}
  bool Contains(long long key) const {
    for (size_t i = Slot(key);; i = (i + 1) & (slots_.size() - 1)) {
      if (slots_[i] == key) return true;
      if (slots_[i] == kEmpty) return false;
    }
  }
  void Insert(long long key) {
    if (2 * (size_ + 1) > slots_.size()) Grow();
    size_t i = Slot(key);
    while (slots_[i] != kEmpty && slots_[i] != key) i = (i + 1) & (slots_.size() - 1);
    if (slots_[i] == kEmpty) ++size_;
    slots_[i] = key;
  }

 private:
  static constexpr long long kEmpty = -1;  // keys are >= 0 (Binning::Key)
  size_t Slot(long long key) const {
    uint64_t h = static_cast<uint64_t>(key) * 0x9E3779B97F4A7C15ULL;  // Fibonacci hashing
    return static_cast<size_t>(h ^ (h >> 29)) & (slots_.size() - 1);
  }
  void Grow() {
    std::vector<long long> old(2 * slots_.size(), kEmpty);
    old.swap(slots_);
    size_ = 0;
    for (long long k : old)
      if (k != kEmpty) Insert(k);
  }
  std::vector<long long> slots_;
  size_t size_ = 0;
};

// A motion primitive's poses every check step, in the frame of the pose it starts
// from: the kinematic bicycle's exact arcs (vehicle::KinematicStep), computed once
// per search instead of two sines and cosines per step and expansion.
struct Primitive {
  bool reverse = false;
  double steer = 0.0;
  std::vector<Pose2> steps;  // after 1, 2, ... checks
};

Pose2 Compose(const Pose2& a, const Pose2& local, double cos_a, double sin_a) {
  return {a.x_m + cos_a * local.x_m - sin_a * local.y_m,
          a.y_m + sin_a * local.x_m + cos_a * local.y_m, a.yaw_rad + local.yaw_rad};
}

// The cost of a Reeds-Shepp path driven from a state in gear `reverse` at steering
// `steer_frac` (of the lock; `first`: the state is the start), under the options' cost
// terms; its arcs are at full lock.
double ShotCost(const CurvePath& p, bool reverse, double steer_frac, bool first,
                const HybridAStarOptions& o) {
  double g = 0.0;
  bool gear = reverse;
  double steer = steer_frac;
  for (size_t k = 0; k < p.pieces.size(); ++k) {
    const PathPiece& piece = p.pieces[k];
    const bool r = piece.length_m < 0.0;
    const double len = std::abs(piece.length_m);
    const double s = piece.type == PieceType::kLeft    ? 1.0
                     : piece.type == PieceType::kRight ? -1.0
                                                       : 0.0;
    g += len * (r ? o.reverse_weight : 1.0) + o.steer_cost_m * len * std::abs(s);
    const bool from_start = k == 0 && first;
    if (from_start ? r : r != gear) g += o.switch_cost_m;
    if (!from_start) g += o.steer_change_cost_m * std::abs(s - steer);
    gear = r;
    steer = s;
  }
  return g;
}

}  // namespace

HybridAStarOptions HybridAStarOptions::Planner() {
  HybridAStarOptions o;
  o.steer_levels = 5;
  o.heuristic = HybridHeuristic::kReedsShepp;
  o.analytic_every = 5;
  o.steer_cost_m = 0.1;
  o.steer_change_cost_m = 0.2;
  o.max_expansions = 200000;
  o.max_length_m = 500.0;
  o.heuristic_weight = 1.5;
  return o;
}

HybridAStarOptions HybridAStarOptions::AnyHeadingPlanner() {
  HybridAStarOptions o = Planner();
  o.goal_yaw_tol_rad = M_PI;
  o.heuristic = HybridHeuristic::kEuclidean;
  return o;
}

const char* ToString(HybridStatus s) {
  switch (s) {
    case HybridStatus::kFound:
      return "found";
    case HybridStatus::kNoPath:
      return "no_path";
    case HybridStatus::kExpansionLimit:
      return "expansion_limit";
    case HybridStatus::kTimeLimit:
      return "time_limit";
    case HybridStatus::kInvalidInput:
      return "invalid_input";
  }
  return "?";
}

double MotionSegment::length_m() const {
  double s = 0.0;
  for (size_t i = 1; i < poses.size(); ++i)
    s += std::hypot(poses[i].x_m - poses[i - 1].x_m, poses[i].y_m - poses[i - 1].y_m);
  return s;
}

// ---- the 2-D heuristic ------------------------------------------------------------
// Dial's bucket queue on integer costs: a straight step is kStraight units, a diagonal
// kDiagonal (99 / 70 = 1.41429, sqrt 2 to 3e-5).
namespace {
// `fine` in cells of `factor` x `factor`, each free where one of its cells is.
OccupancyGrid Coarsen(const OccupancyGrid& fine, int factor) {
  if (factor <= 1) return fine;
  OccupancyGrid g((fine.width() + factor - 1) / factor, (fine.height() + factor - 1) / factor,
                  fine.resolution_m() * factor, fine.origin_x_m(), fine.origin_y_m(),
                  Cell::kOccupied, fine.origin_yaw_rad());
  for (int r = 0; r < fine.height(); ++r) {
    for (int c = 0; c < fine.width(); ++c) {
      if (fine.at({c, r}) == Cell::kFree) g.set({c / factor, r / factor}, Cell::kFree);
    }
  }
  return g;
}

int CoarseFactor(const OccupancyGrid& g, double cell_m) {
  if (!(std::isfinite(cell_m) && cell_m >= 0.0)) {
    throw std::invalid_argument(fmt::format("ObstacleDistance: cell_m {}: not >= 0", cell_m));
  }
  return std::max(1, static_cast<int>(std::lround(cell_m / g.resolution_m())));
}
}  // namespace

ObstacleDistance::ObstacleDistance(const OccupancyGrid& free_space, double goal_x_m,
                                   double goal_y_m, double cell_m)
    : grid_(Coarsen(free_space, CoarseFactor(free_space, cell_m))),
      dist_(static_cast<size_t>(grid_.width()) * grid_.height(),
            std::numeric_limits<float>::infinity()) {
  const std::optional<CellIndex> goal = grid_.WorldToCell(goal_x_m, goal_y_m);
  if (!goal) return;
  constexpr int kStraight = 70, kDiagonal = 99, kBuckets = kDiagonal + 1;
  const int w = grid_.width();
  std::vector<int> units(dist_.size(), std::numeric_limits<int>::max());
  std::vector<std::vector<int>> buckets(kBuckets);
  const int g0 = goal->row * w + goal->col;
  units[g0] = 0;
  buckets[0].push_back(g0);
  size_t pending = 1;
  for (int cur = 0; pending > 0; ++cur) {
    std::vector<int>& bucket = buckets[cur % kBuckets];
    while (!bucket.empty()) {
      const int i = bucket.back();
      bucket.pop_back();
      --pending;
      if (units[i] != cur) continue;  // reached more cheaply since
      const int c = i % w, r = i / w;
      for (int dr = -1; dr <= 1; ++dr) {
        for (int dc = -1; dc <= 1; ++dc) {
          if ((dr == 0 && dc == 0) || grid_.IsBlocked({c + dc, r + dr})) continue;
          const int j = i + dr * w + dc;
          const int nd = cur + ((dr != 0 && dc != 0) ? kDiagonal : kStraight);
          if (nd < units[j]) {
            units[j] = nd;
            buckets[nd % kBuckets].push_back(j);
            ++pending;
          }
        }
      }
    }
  }
  const double unit_m = grid_.resolution_m() / kStraight;
  for (size_t i = 0; i < units.size(); ++i) {
    if (units[i] != std::numeric_limits<int>::max())
      dist_[i] = static_cast<float>(units[i] * unit_m);
  }
}

double ObstacleDistance::At(double x_m, double y_m) const {
  const std::optional<CellIndex> c = grid_.WorldToCell(x_m, y_m);
  if (!c) return kInf;
  const double d = dist_[static_cast<size_t>(c->row) * grid_.width() + c->col];
  return std::isfinite(d) ? std::max(0.0, d - grid_.resolution_m()) : kInf;
}

// ---- footprint ----------------------------------------------------------------------
CircleFootprint CircleFootprint::Disc(const vehicle::AckermannParams& vehicle, double radius_m) {
  CircleFootprint f;
  f.offsets_m = {0.5 * vehicle.wheelbase_m};
  f.radius_m = radius_m;
  return f;
}

namespace {
void CheckFootprint(const CircleFootprint& fp) {
  if (fp.offsets_m.empty()) throw std::invalid_argument("footprint: no circles");
  if (!(fp.radius_m > 0.0 && fp.radius_m <= 100.0)) {
    throw std::invalid_argument(
        fmt::format("footprint: radius_m {}: not in (0, 100]", fp.radius_m));
  }
  for (double o : fp.offsets_m) {
    if (!std::isfinite(o)) throw std::invalid_argument("footprint: offsets_m: not finite");
  }
}
}  // namespace

std::function<bool(const Pose2&)> FootprintCollisionTest(const OccupancyGrid& raw,
                                                         const CircleFootprint& fp) {
  CheckFootprint(fp);
  OccupancyGrid blocked = raw;  // unknown cells count as obstacles
  for (int r = 0; r < raw.height(); ++r) {
    for (int c = 0; c < raw.width(); ++c) {
      if (raw.at({c, r}) == Cell::kUnknown) blocked.set({c, r}, Cell::kOccupied);
    }
  }
  auto field = std::make_shared<const std::vector<float>>(DistanceField(blocked));
  auto grid = std::make_shared<const OccupancyGrid>(std::move(blocked));
  const double need = fp.radius_m + grid->resolution_m() * M_SQRT2;
  return [field, grid, fp, need](const Pose2& q) {
    const double c = std::cos(q.yaw_rad), s = std::sin(q.yaw_rad);
    for (double off : fp.offsets_m) {
      const std::optional<CellIndex> cell = grid->WorldToCell(q.x_m + off * c, q.y_m + off * s);
      if (!cell) return true;
      if ((*field)[static_cast<size_t>(cell->row) * grid->width() + cell->col] < need) return true;
    }
    return false;
  };
}

OccupancyGrid ReferencePointSpace(const OccupancyGrid& raw, const CircleFootprint& fp) {
  CheckFootprint(fp);
  double keep = 0.0;
  for (double o : fp.offsets_m) keep = std::max(keep, fp.radius_m - std::abs(o));
  return Inflate(raw, std::max(0.0, keep - raw.resolution_m()));
}

// ---- the search -----------------------------------------------------------------------
HybridAStarResult PlanHybridAStar(const Pose2& start, const Pose2& goal,
                                  const vehicle::AckermannParams& vehicle,
                                  const std::function<bool(const Pose2&)>& in_collision,
                                  const HybridAStarOptions& o, const ObstacleDistance* od) {
  HybridAStarOptionsSchema().Validate(o);
  const auto t0 = std::chrono::steady_clock::now();
  auto elapsed = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  };
  HybridAStarResult res;
  for (double v : {start.x_m, start.y_m, start.yaw_rad, goal.x_m, goal.y_m, goal.yaw_rad}) {
    if (!std::isfinite(v)) {
      res.status = HybridStatus::kInvalidInput;
      res.message = "start or goal pose is not finite";
      return res;
    }
  }
  const double radius_m = 1.0 / vehicle::MaxCurvature(vehicle);
  auto at_goal = [&](const Pose2& q) {
    return std::hypot(q.x_m - goal.x_m, q.y_m - goal.y_m) <= o.goal_position_tol_m &&
           std::abs(WrapAngle(q.yaw_rad - goal.yaw_rad)) <= o.goal_yaw_tol_rad;
  };
  auto h = [&](const Pose2& q) {
    double d = std::hypot(q.x_m - goal.x_m, q.y_m - goal.y_m);
    if (o.heuristic == HybridHeuristic::kReedsShepp) {
      d = std::max(d, ReedsSheppLength(q, goal, radius_m));
    }
    if (od != nullptr) d = std::max(d, od->At(q.x_m, q.y_m));
    return o.heuristic_weight * d;
  };
  const Binning bins{o.xy_resolution_m,
                     static_cast<double>(std::max(
                         1, static_cast<int>(std::lround(2.0 * M_PI / o.yaw_resolution_rad))))};

  std::vector<Node> nodes;
  nodes.reserve(4096);
  nodes.push_back({start, 0.0, -1, false, 0.0, 0.0, -1});
  std::vector<CurvePath> shots;
  BinSet closed;                         // bins expanded
  using Entry = std::pair<double, int>;  // (f, node)
  std::priority_queue<Entry, std::vector<Entry>, std::greater<Entry>> open;
  std::vector<double> steers;
  for (int i = 0; i < o.steer_levels; ++i)
    steers.push_back(vehicle.max_steer_rad * (2.0 * i / (o.steer_levels - 1) - 1.0));
  const int checks = std::max(1, static_cast<int>(std::ceil(o.primitive_m / o.check_step_m)));
  const double ds = o.primitive_m / checks;
  std::vector<Primitive> primitives;
  for (bool reverse : {false, true}) {
    for (double steer : steers) {
      Primitive pr{reverse, steer, {}};
      Pose2 q{0.0, 0.0, 0.0};
      for (int n = 0; n < checks; ++n) {
        q = vehicle::KinematicStep(vehicle, q, reverse ? -ds : ds, steer, 1.0);
        pr.steps.push_back(q);
      }
      primitives.push_back(std::move(pr));
    }
  }
  const double g_max = o.max_length_m * o.reverse_weight;

  int goal_node = at_goal(start) ? 0 : -1;
  const double h0 = goal_node < 0 ? h(start) : 0.0;
  if (goal_node < 0 && std::isfinite(h0)) open.push({h0, 0});
  bool out_of_time = false;
  // A Reeds-Shepp shot from node i to the goal: its index in `nodes` when free.
  auto try_shot = [&](int i) {
    const Node& nd = nodes[i];
    const CurvePath p = ShortestReedsShepp(nd.pose, goal, radius_m);
    const double g = nd.g + ShotCost(p, nd.reverse, nd.steer / vehicle.max_steer_rad, i == 0, o);
    if (g > g_max) return -1;
    const bool free = VisitSamples(
        nd.pose, p, ds, [&](const PathSample& q) { return q.s_m == 0.0 || !in_collision(q.pose); });
    if (!free) return -1;
    shots.push_back(p);
    const bool last_reverse = !p.pieces.empty() && p.pieces.back().length_m < 0.0;
    nodes.push_back(
        {goal, g, i, last_reverse, 0.0, p.length_m(), static_cast<int>(shots.size()) - 1});
    return static_cast<int>(nodes.size()) - 1;
  };
  while (goal_node < 0 && !open.empty()) {
    const auto [f, i] = open.top();
    open.pop();
    const long long k = bins.Key(nodes[i].pose);
    if (closed.Contains(k)) continue;
    closed.Insert(k);
    if (++res.expansions > o.max_expansions) break;
    if (o.time_limit_s > 0.0 && elapsed() > o.time_limit_s) {
      out_of_time = true;
      break;
    }
    if (o.analytic_every > 0 && (res.expansions - 1) % o.analytic_every == 0) {
      goal_node = try_shot(i);
      if (goal_node >= 0) break;
    }
    const Pose2 from = nodes[i].pose;
    const double cos_from = std::cos(from.yaw_rad), sin_from = std::sin(from.yaw_rad);
    for (const Primitive& pr : primitives) {
      const bool reverse = pr.reverse;
      const double steer = pr.steer;
      Pose2 q = from;
      bool hit = false, reached = false;
      int n = 0;
      while (n < checks && !hit && !reached) {
        q = Compose(from, pr.steps[n], cos_from, sin_from);
        ++n;
        hit = in_collision(q);
        reached = !hit && at_goal(q);
      }
      if (hit) continue;
      const double len = n * ds;
      double g = nodes[i].g + len * (reverse ? o.reverse_weight : 1.0);
      if (i != 0 && nodes[i].reverse != reverse) g += o.switch_cost_m;
      if (i == 0 && reverse) g += o.switch_cost_m;  // starting in reverse is a change too
      g += o.steer_cost_m * len * std::abs(steer) / vehicle.max_steer_rad;
      if (i != 0) {
        g += o.steer_change_cost_m * std::abs(steer - nodes[i].steer) / vehicle.max_steer_rad;
      }
      if (g > g_max) continue;
      if (closed.Contains(bins.Key(q))) continue;
      const double hq = reached ? 0.0 : h(q);
      if (!std::isfinite(hq)) continue;
      nodes.push_back({q, g, i, reverse, steer, len, -1});
      if (reached) {
        goal_node = static_cast<int>(nodes.size()) - 1;
        break;
      }
      open.push({g + hq, static_cast<int>(nodes.size()) - 1});
    }
  }
  res.time_s = elapsed();
  if (goal_node < 0) {
    if (out_of_time) {
      res.status = HybridStatus::kTimeLimit;
      res.message = fmt::format("no path within the time limit of {} s ({} expansions)",
                                o.time_limit_s, res.expansions);
    } else if (res.expansions > o.max_expansions) {
      res.status = HybridStatus::kExpansionLimit;
      res.message = fmt::format("no path within {} expansions", o.max_expansions);
    } else {
      res.status = HybridStatus::kNoPath;
      res.message = !std::isfinite(h0) ? "the goal cannot be reached from the start on the 2-D grid"
                                       : "no collision-free path reaches the goal pose";
    }
    return res;
  }
  // Chain of primitives (and the final shot), start to goal, every ds or less, grouped by gear.
  std::vector<int> chain;
  for (int i = goal_node; i > 0; i = nodes[i].parent) chain.push_back(i);
  std::reverse(chain.begin(), chain.end());
  auto append = [&res](const Pose2& from, const Pose2& q, bool reverse) {
    if (res.segments.empty() || res.segments.back().reverse != reverse) {
      MotionSegment seg;
      seg.reverse = reverse;
      seg.poses.push_back(from);
      res.segments.push_back(seg);
    }
    res.segments.back().poses.push_back(q);
  };
  for (int i : chain) {
    const Node& nd = nodes[i];
    Pose2 q = nodes[nd.parent].pose;
    if (nd.shot >= 0) {
      const std::vector<PathSample> samples = SamplePath(q, shots[nd.shot], ds);
      for (size_t s = 1; s < samples.size(); ++s) {
        append(samples[s - 1].pose, samples[s].pose, samples[s].reverse);
      }
      res.analytic = true;
      continue;
    }
    const int n = std::max(1, static_cast<int>(std::lround(nd.length / ds)));
    for (int s = 0; s < n; ++s) {
      const Pose2 from = q;
      q = vehicle::KinematicStep(vehicle, q, nd.reverse ? -ds : ds, nd.steer, 1.0);
      append(from, q, nd.reverse);
    }
  }
  res.found = true;
  res.status = HybridStatus::kFound;
  for (const auto& s : res.segments) res.length_m += s.length_m();
  res.gear_changes = std::max(0, static_cast<int>(res.segments.size()) - 1);
  return res;
}

}  // namespace strnav::planning
