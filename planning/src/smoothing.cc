#include "strnav/planning/smoothing.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <stdexcept>

#include <fmt/format.h>

#include "strnav/common/atomic_file.h"
#include "strnav/optimization/nlopt_backend.h"
#include "strnav/planning/inflation.h"
#include "strnav/planning/polyline.h"

namespace strnav::planning {

std::vector<Eigen::Vector2d> Resample(const std::vector<Eigen::Vector2d>& p, double spacing) {
  if (p.size() < 2) return p;
  const std::vector<double> s = ArcLengths(p);
  const double length = s.back();
  if (length <= 0.0) return {p.front(), p.back()};
  const int n = std::max(2, static_cast<int>(std::ceil(length / spacing)) + 1);
  std::vector<Eigen::Vector2d> out;
  out.reserve(n);
  size_t seg = 1;
  for (int k = 0; k < n; ++k) {
    const double sk = length * k / (n - 1);
    while (seg + 1 < p.size() && s[seg] < sk) ++seg;
    const double span = s[seg] - s[seg - 1];
    const double a = span > 0.0 ? std::clamp((sk - s[seg - 1]) / span, 0.0, 1.0) : 0.0;
    out.push_back((1.0 - a) * p[seg - 1] + a * p[seg]);
  }
  out.back() = p.back();
  return out;
}

double DiscreteCurvature(const Eigen::Vector2d& p0, const Eigen::Vector2d& p1,
                         const Eigen::Vector2d& p2, Eigen::Vector2d* gradient) {
  const Eigen::Vector2d a = p1 - p0, b = p2 - p1;
  const double la = a.norm(), lb = b.norm();
  const double ds = 0.5 * (la + lb);
  if (!(la > 0.0 && lb > 0.0)) {
    if (gradient) gradient[0] = gradient[1] = gradient[2] = Eigen::Vector2d::Zero();
    return 0.0;
  }
  const double theta = std::atan2(a.x() * b.y() - a.y() * b.x(), a.dot(b));
  const double kappa = theta / ds;
  if (gradient) {
    // theta = angle(b) - angle(a), d angle(v) / dv = perp(v) / |v|^2 with
    // perp(v) = (-v_y, v_x); d ds / da = a / (2 |a|), likewise for b.
    const Eigen::Vector2d perp_a(-a.y(), a.x()), perp_b(-b.y(), b.x());
    const Eigen::Vector2d dk_da = (-perp_a / (la * la) - kappa * 0.5 * a / la) / ds;
    const Eigen::Vector2d dk_db = (perp_b / (lb * lb) - kappa * 0.5 * b / lb) / ds;
    gradient[0] = -dk_da;
    gradient[1] = dk_da - dk_db;
    gradient[2] = dk_db;
  }
  return kappa;
}

double MaxDiscreteCurvature(const std::vector<Eigen::Vector2d>& q) {
  double kmax = 0.0;
  for (size_t i = 1; i + 1 < q.size(); ++i) {
    kmax = std::max(kmax, std::abs(DiscreteCurvature(q[i - 1], q[i], q[i + 1])));
  }
  return kmax;
}

namespace {
// The largest raw clearance of a cell the inflation blocks: below it the body touches.
double BodyDistance(const OccupancyGrid& raw, const OccupancyGrid& inflated,
                    const std::vector<float>& field) {
  double d = 0.0;
  for (int r = 0; r < raw.height(); ++r) {
    for (int c = 0; c < raw.width(); ++c) {
      if (inflated.IsBlocked({c, r}) && !raw.IsBlocked({c, r})) {
        d = std::max(d, static_cast<double>(field[static_cast<size_t>(r) * raw.width() + c]));
      }
    }
  }
  return d;
}
}  // namespace

PathSmoother::PathSmoother(const OccupancyGrid& raw, const OccupancyGrid& inflated)
    : raw_(raw),
      inflated_(inflated),
      field_(std::make_shared<const std::vector<float>>(DistanceField(raw))),
      body_distance_m_(BodyDistance(raw, inflated, *field_)),
      cos_yaw_(std::cos(raw.origin_yaw_rad())),
      sin_yaw_(std::sin(raw.origin_yaw_rad())) {}

PathSmoother::PathSmoother(const PathSmoother& base, const OccupancyGrid& inflated)
    : raw_(base.raw_),
      inflated_(inflated),
      field_(base.field_),
      cos_yaw_(base.cos_yaw_),
      sin_yaw_(base.sin_yaw_) {
  if (inflated.width() != raw_.width() || inflated.height() != raw_.height() ||
      inflated.resolution_m() != raw_.resolution_m() ||
      inflated.origin_x_m() != raw_.origin_x_m() || inflated.origin_y_m() != raw_.origin_y_m() ||
      inflated.origin_yaw_rad() != raw_.origin_yaw_rad()) {
    throw std::invalid_argument(
        "PathSmoother: the inflated grid's geometry differs from the raw map's");
  }
  body_distance_m_ = BodyDistance(raw_, inflated, *field_);
}

double PathSmoother::Clearance(const Eigen::Vector2d& p, Eigen::Vector2d* gradient) const {
  // Grid-frame coordinates in cells, then bilinear interpolation between centres.
  const double c = cos_yaw_, s = sin_yaw_;
  const double dx = p.x() - raw_.origin_x_m(), dy = p.y() - raw_.origin_y_m();
  const double res = raw_.resolution_m();
  const double u = (c * dx + s * dy) / res - 0.5, v = (-s * dx + c * dy) / res - 0.5;
  if (gradient) gradient->setZero();
  if (!(u >= 0.0 && v >= 0.0 && u < raw_.width() - 1 && v < raw_.height() - 1)) return 0.0;
  const int c0 = static_cast<int>(u), r0 = static_cast<int>(v);
  const double fu = u - c0, fv = v - r0;
  const auto f = [&](int cc, int rr) {
    return static_cast<double>((*field_)[static_cast<size_t>(rr) * raw_.width() + cc]);
  };
  const double f00 = f(c0, r0), f10 = f(c0 + 1, r0), f01 = f(c0, r0 + 1), f11 = f(c0 + 1, r0 + 1);
  const double value =
      (1 - fu) * (1 - fv) * f00 + fu * (1 - fv) * f10 + (1 - fu) * fv * f01 + fu * fv * f11;
  if (gradient) {
    const double du = ((1 - fv) * (f10 - f00) + fv * (f11 - f01)) / res;  // per metre, grid x
    const double dv = ((1 - fu) * (f01 - f00) + fu * (f11 - f10)) / res;
    *gradient = Eigen::Vector2d(c * du - s * dv, s * du + c * dv);
  }
  return value;
}

std::optional<Eigen::Vector2d> PathSmoother::FirstBlocked(
    const std::vector<Eigen::Vector2d>& pts) const {
  const double step = 0.25 * inflated_.resolution_m();
  auto free_at = [&](const Eigen::Vector2d& q) {
    const auto cell = inflated_.WorldToCell(q.x(), q.y());
    return cell && !inflated_.IsBlocked(*cell);
  };
  if (pts.empty()) return std::nullopt;
  if (!free_at(pts.front())) return pts.front();
  for (size_t i = 1; i < pts.size(); ++i) {
    const Eigen::Vector2d d = pts[i] - pts[i - 1];
    const int n = std::max(1, static_cast<int>(std::ceil(d.norm() / step)));
    for (int k = 1; k <= n; ++k) {
      const Eigen::Vector2d q = pts[i - 1] + d * (static_cast<double>(k) / n);
      if (!free_at(q)) return q;
    }
  }
  return std::nullopt;
}

bool PathSmoother::CollisionFree(const std::vector<Eigen::Vector2d>& pts) const {
  return !pts.empty() && !FirstBlocked(pts);
}

namespace {

// The smoothing cost (smoothing.h) of the terms that involve the points lo..hi of the
// path x (n points, the ends fixed): the length of the edges lo-1 .. hi, the bending and
// the curvature penalty of the vertices lo-1 .. hi+1 (interior ones), the clearance of
// the points lo..hi. lo = 1, hi = n-2 is the whole cost; a window's terms cost O(its
// points). `g` (n entries, optional) receives the gradient of each of lo..hi (only
// those entries are written). False when the cost is not finite.
struct PathCost {
  const PathSmoother* smoother = nullptr;
  const SmootherOptions* o = nullptr;
  double h = 0.0;  // the even spacing
  double w_curvature = 0.0, w_clearance = 0.0, clearance_m = 0.0;
  double w_body = 0.0, body_m = 0.0;  // the body term: w_body max(0, body_m - d)^2 h

  bool operator()(const std::vector<Eigen::Vector2d>& x, int lo, int hi, double* f,
                  std::vector<Eigen::Vector2d>* g) const {
    const int n = static_cast<int>(x.size());
    const double h2 = h * h;
    if (g != nullptr) {
      for (int i = lo; i <= hi; ++i) (*g)[i].setZero();
    }
    const auto add = [&](int i, const Eigen::Vector2d& d) {
      if (g != nullptr && i >= lo && i <= hi) (*g)[i] += d;
    };
    double cost = 0.0;
    for (int i = lo - 1; i <= hi; ++i) {  // length
      const Eigen::Vector2d e = x[i + 1] - x[i];
      cost += o->w_length * e.squaredNorm() / h;
      add(i + 1, 2 * o->w_length * e / h);
      add(i, -2 * o->w_length * e / h);
    }
    for (int i = std::max(1, lo - 1); i <= std::min(n - 2, hi + 1); ++i) {
      const Eigen::Vector2d sdd = x[i - 1] - 2 * x[i] + x[i + 1];
      // Bending: kappa^2 h = |sdd|^2 / h^3.
      Eigen::Vector2d ds = 2 * o->w_smooth * sdd / (h2 * h);
      cost += o->w_smooth * sdd.squaredNorm() / (h2 * h);
      add(i - 1, ds);
      add(i, -2 * ds);
      add(i + 1, ds);
      if (w_curvature > 0.0) {
        // The penalty's measure is the constraints' (DiscreteCurvature), below the limit
        // by curvature_penalty_margin, so its solution mostly meets them already.
        const double limit = (1.0 - o->curvature_penalty_margin) * o->max_curvature_inv_m;
        const Eigen::Vector2d a = x[i] - x[i - 1], b = x[i + 1] - x[i];
        const double cross = a.x() * b.y() - a.y() * b.x(), dot = a.dot(b);
        // theta <= |cross| / dot when dot > 0: below the limit without the atan2.
        const double mean_length = 0.5 * (a.norm() + b.norm());
        if (!(dot > 0.0 && std::abs(cross) <= limit * mean_length * dot)) {
          Eigen::Vector2d dk[3];
          const double kappa = DiscreteCurvature(x[i - 1], x[i], x[i + 1], dk);
          if (std::abs(kappa) > limit) {
            const double excess = std::abs(kappa) - limit;
            cost += w_curvature * excess * excess * h;
            const double c = 2 * w_curvature * excess * h * (kappa > 0 ? 1.0 : -1.0);
            add(i - 1, c * dk[0]);
            add(i, c * dk[1]);
            add(i + 1, c * dk[2]);
          }
        }
      }
    }
    for (int i = lo; i <= hi; ++i) {  // clearance
      Eigen::Vector2d dgrad;
      const double d = smoother->Clearance(x[i], g != nullptr ? &dgrad : nullptr);
      if (d < clearance_m) {
        cost += w_clearance * (clearance_m - d) * (clearance_m - d) * h;
        add(i, -2 * w_clearance * (clearance_m - d) * h * dgrad);
      }
      if (d < body_m) {
        cost += w_body * (body_m - d) * (body_m - d) * h;
        add(i, -2 * w_body * (body_m - d) * h * dgrad);
      }
    }
    *f = cost;
    return std::isfinite(cost);
  }
};

// The curvature limit as a hard constraint, from the penalty solution z (the interior
// points of an n-point path, 2 coordinates each): every interior vertex must satisfy
// |kappa_i| <= (1 - margin) kappa_max, kappa_i = theta_i / ds_i (turn angle over the
// mean of the two segment lengths: DiscreteCurvature, the measure SmoothResult
// reports). The violations are local (tight corners, the first samples next to a
// fixed end), so only windows of +-curvature_window samples around them are free.
// Overlapping windows merge; each merged window (at most max_window_points points,
// longer ones are cut) is one small constrained NLopt solve (SLSQP by default, analytic Jacobians)
// with the rest of the path fixed: the terms of `cost` its points enter (without the
// curvature penalty) and the curvature constraints of every vertex its points move. Up to six
// rounds: the windows of new violations join the earlier ones, and a window whose vertices all meet
// the limit is not solved again (a restarted SLSQP often ends a solve the last one left with a
// round-off error). Small solves keep SLSQP's dense linear algebra cheap (its cost grows with the
// cube of the variables). Stops at `deadline` or when `budget` evaluations are spent.
struct ImposeOutcome {
  bool met = false;           // no vertex above the target
  int worst_vertex = -1;      // where it is not
  double worst_kappa = 0;     // its curvature
  bool timed_out = false;     // max_time_s
  bool budget_spent = false;  // max_constrained_evaluations
};

ImposeOutcome ImposeCurvature(const PathCost& cost, const SmootherOptions& o,
                              const std::vector<Eigen::Vector2d>& init, Eigen::VectorXd* z_io,
                              int* evaluations, int* budget,
                              const std::chrono::steady_clock::time_point& deadline) {
  const int n = static_cast<int>(init.size()), m = n - 2;
  const double target = o.max_curvature_inv_m * (1.0 - o.curvature_margin);
  Eigen::VectorXd& z = *z_io;
  std::vector<Eigen::Vector2d> x(init);
  const auto points = [&](const Eigen::VectorXd& zz) {
    for (int i = 0; i < m; ++i) x[i + 1] = zz.segment<2>(2 * i);
  };
  const auto curvature = [&](int v) { return DiscreteCurvature(x[v - 1], x[v], x[v + 1]); };
  ImposeOutcome out;
  opt::NloptSolver solver;
  std::vector<char> free_point(n, 0);  // window points (1 .. n-2), kept from round to round
  for (int round = 0; round < 6; ++round) {
    points(z);
    bool violated = false;
    std::vector<char> hot(n, 0);  // vertices above the target
    for (int v = 1; v + 1 < n; ++v) {
      if (std::abs(curvature(v)) <= target) continue;
      violated = true;
      hot[v] = 1;
      for (int q = std::max(1, v - o.curvature_window);
           q <= std::min(n - 2, v + o.curvature_window); ++q) {
        free_point[q] = 1;
      }
    }
    if (!violated) break;
    // Runs of free points, cut at max_window_points; a piece is solved when one of the
    // vertices it constrains is above the target.
    std::vector<std::pair<int, int>> pieces;
    for (int q = 1; q + 1 < n;) {
      if (!free_point[q]) {
        ++q;
        continue;
      }
      int end = q;
      while (end + 1 < n - 1 && free_point[end + 1] && end - q + 1 < o.max_window_points) ++end;
      bool needed = false;
      for (int v = std::max(1, q - 1); v <= std::min(n - 2, end + 1); ++v) needed |= hot[v];
      if (needed) pieces.push_back({q, end});
      q = end + 1;
    }
    for (const auto& piece : pieces) {
      // Plain copies: lambdas below use them (clang does not capture structured bindings in C++17).
      const int lo = piece.first, hi = piece.second;
      const double left_s =
          std::chrono::duration<double>(deadline - std::chrono::steady_clock::now()).count();
      if (left_s <= 0.0 || *budget <= 0) {
        out.timed_out = left_s <= 0.0;
        out.budget_spent = !out.timed_out;
        break;
      }
      const int k = hi - lo + 1;
      const int v0 = std::max(1, lo - 1), v1 = std::min(n - 2, hi + 1);  // constrained vertices
      const int r = v1 - v0 + 1;
      // The window's points in x, the rest of the path fixed at z.
      points(z);
      std::vector<Eigen::Vector2d> g(n);
      const auto place = [&](const opt::ConstVectorRef& y) {
        for (int i = 0; i < k; ++i) x[lo + i] = y.segment<2>(2 * i);
      };
      opt::NlpProblem p;
      p.x0 = z.segment(2 * (lo - 1), 2 * k);
      p.x_lower = Eigen::VectorXd::Constant(2 * k, -std::numeric_limits<double>::infinity());
      p.x_upper = Eigen::VectorXd::Constant(2 * k, std::numeric_limits<double>::infinity());
      p.objective = [&](const opt::ConstVectorRef& y, double* f) {
        place(y);
        return cost(x, lo, hi, f, nullptr);
      };
      p.gradient = [&](const opt::ConstVectorRef& y, opt::VectorRef gy) {
        place(y);
        double f = 0.0;
        if (!cost(x, lo, hi, &f, &g)) return false;
        for (int i = 0; i < k; ++i) gy.segment<2>(2 * i) = g[lo + i];
        return true;
      };
      // Row c: the curvature of vertex v0 + c.
      p.c_lower = Eigen::VectorXd::Constant(r, -target);
      p.c_upper = Eigen::VectorXd::Constant(r, target);
      for (int c = 0; c < r; ++c) {
        const int v = v0 + c;
        for (int q = v - 1; q <= v + 1; ++q) {
          if (q < lo || q > hi) continue;
          for (int d = 0; d < 2; ++d) {
            p.jacobian_rows.push_back(c);
            p.jacobian_cols.push_back(2 * (q - lo) + d);
          }
        }
      }
      p.constraints = [&](const opt::ConstVectorRef& y, opt::VectorRef c) {
        place(y);
        for (int i = 0; i < r; ++i) c[i] = curvature(v0 + i);
        return true;
      };
      p.jacobian = [&](const opt::ConstVectorRef& y, opt::VectorRef values) {
        place(y);
        int e = 0;
        for (int i = 0; i < r; ++i) {
          const int v = v0 + i;
          Eigen::Vector2d d[3];
          DiscreteCurvature(x[v - 1], x[v], x[v + 1], d);
          for (int q = v - 1; q <= v + 1; ++q) {
            if (q < lo || q > hi) continue;
            values[e++] = d[q - v + 1].x();
            values[e++] = d[q - v + 1].y();
          }
        }
        return true;
      };
      opt::NlpOptions co;
      co.algorithm = o.constrained_algorithm;
      co.max_iterations = std::min(o.max_constrained_iterations, *budget);
      co.time_limit_s = left_s;
      co.tolerance = 1e-6;
      co.constraint_tolerance = 1e-6;
      opt::NlpSolution s;
      if (opt::Error e = solver.Solve(p, co, &s); !e.ok()) throw std::runtime_error(e.message);
      *evaluations += s.summary.function_evaluations;
      *budget -= s.summary.function_evaluations;
      const bool usable = s.summary.status == opt::SolveStatus::kSolved ||
                          s.summary.status == opt::SolveStatus::kMaxIterations ||
                          s.summary.status == opt::SolveStatus::kTimeLimit ||
                          s.summary.status == opt::SolveStatus::kNumericalError;
      if (usable && s.x.allFinite()) z.segment(2 * (lo - 1), 2 * k) = s.x;  // judged by the caller
    }
    if (out.timed_out || out.budget_spent) break;
  }
  points(z);
  out.met = true;
  for (int v = 1; v + 1 < n; ++v) {
    const double kv = std::abs(curvature(v));
    if (kv > o.max_curvature_inv_m && kv > out.worst_kappa) {
      out.met = false;
      out.worst_vertex = v;
      out.worst_kappa = kv;
    }
  }
  return out;
}

}  // namespace

SmoothResult PathSmoother::Smooth(const std::vector<Eigen::Vector2d>& path,
                                  const SmootherOptions& o) const {
  SmootherOptionsSchema().Validate(o);
  const auto t0 = std::chrono::steady_clock::now();
  SmoothResult out;
  out.points_m = path;
  out.collision_free = CollisionFree(path);
  auto finish = [&]() {
    out.time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    double dmin = std::numeric_limits<double>::infinity();
    for (const Eigen::Vector2d& q : out.points_m) dmin = std::min(dmin, Clearance(q));
    out.max_curvature_inv_m = MaxDiscreteCurvature(out.points_m);
    out.min_clearance_m = dmin;
    return out;
  };
  const std::vector<Eigen::Vector2d> init = Resample(path, o.spacing_m);
  const int n = static_cast<int>(init.size());
  if (n < 3) {
    out.message = "path too short to smooth";
    return finish();
  }
  double length = 0.0;
  for (int i = 1; i < n; ++i) length += (init[i] - init[i - 1]).norm();
  const double h = length / (n - 1);

  double w_clear = o.w_clearance, clearance = o.clearance_m;
  const auto deadline = t0 + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                 std::chrono::duration<double>(o.max_time_s));
  const int m = n - 2;
  int budget = o.max_constrained_evaluations;  // SLSQP evaluations left
  const auto points_of = [&](const Eigen::VectorXd& z) {
    std::vector<Eigen::Vector2d> x(init);
    for (int i = 0; i < m; ++i) x[i + 1] = z.segment<2>(2 * i);
    return x;
  };
  opt::NloptSolver solver;
  for (int attempt = 1; attempt <= o.max_attempts; ++attempt) {
    out.attempts = attempt;
    // Cost and gradient over all interior points.
    PathCost cost{this,    &o,        h,        o.w_curvature,
                  w_clear, clearance, o.w_body, body_distance_m_ + raw_.resolution_m()};
    std::vector<Eigen::Vector2d> xe(init), g(n);
    const auto eval = [&](const opt::ConstVectorRef& z, double* f, Eigen::VectorXd* grad) {
      for (int i = 0; i < m; ++i) xe[i + 1] = z.segment<2>(2 * i);
      if (!cost(xe, 1, n - 2, f, grad != nullptr ? &g : nullptr)) return false;
      if (grad) {
        for (int i = 0; i < m; ++i) grad->segment<2>(2 * i) = g[i + 1];
      }
      return true;
    };
    opt::NlpProblem p;
    p.x0.resize(2 * m);
    for (int i = 0; i < m; ++i) p.x0.segment<2>(2 * i) = init[i + 1];
    p.x_lower = Eigen::VectorXd::Constant(2 * m, -std::numeric_limits<double>::infinity());
    p.x_upper = Eigen::VectorXd::Constant(2 * m, std::numeric_limits<double>::infinity());
    p.objective = [&](const opt::ConstVectorRef& z, double* f) { return eval(z, f, nullptr); };
    p.gradient = [&](const opt::ConstVectorRef& z, opt::VectorRef g) {
      double f = 0.0;
      Eigen::VectorXd gv(2 * m);
      const bool ok = eval(z, &f, &gv);
      g = gv;
      return ok;
    };
    opt::NlpOptions no;
    no.algorithm = o.algorithm;
    no.max_iterations = o.max_iterations;
    no.tolerance = 1e-6;
    no.backend_options = {{"vector_storage", 10}};
    no.time_limit_s = std::max(
        1e-3, std::chrono::duration<double>(deadline - std::chrono::steady_clock::now()).count());
    // Continuation on the curvature penalty: each stage starts where the last ended,
    // with a ten times heavier weight, so the limit is approached without the
    // ill-conditioning of a heavy weight from the start.
    opt::NlpSolution sol;  // with no stages: the resampled path itself
    sol.x = p.x0;
    sol.summary.status = opt::SolveStatus::kSolved;
    bool stalled = false;
    for (int stage = 0; stage < o.curvature_stages; ++stage) {
      const opt::Error e = solver.Solve(p, no, &sol);
      if (!e.ok()) {
        out.message = "smoother: " + e.message;
        return finish();
      }
      out.evaluations += sol.summary.function_evaluations;
      if (sol.summary.status == opt::SolveStatus::kNumericalError) {
        // L-BFGS's line search can stall under the heavy weights of the last stages (the
        // distance field is bilinear, its gradient steps at cell edges): the stages end
        // at the best point it reached.
        stalled = true;
        if (!sol.x.allFinite()) sol.x = p.x0;
        break;
      }
      if (sol.summary.status != opt::SolveStatus::kSolved &&
          sol.summary.status != opt::SolveStatus::kMaxIterations) {
        break;
      }
      no.time_limit_s = std::max(
          1e-3, std::chrono::duration<double>(deadline - std::chrono::steady_clock::now()).count());
      p.x0 = sol.x;
      cost.w_curvature *= 10.0;
    }
    cost.w_curvature = 0.0;  // from here on the curvature limit is a constraint (when hard)
    const bool usable = stalled || sol.summary.status == opt::SolveStatus::kSolved ||
                        sol.summary.status == opt::SolveStatus::kMaxIterations ||
                        sol.summary.status == opt::SolveStatus::kTimeLimit;
    out.status = sol.summary.status;
    if (!usable) {
      out.message = std::string("NLopt: ") + opt::ToString(sol.summary.status);
      break;
    }
    ImposeOutcome imposed;
    imposed.met = true;
    if (o.hard_curvature) {
      try {
        imposed = ImposeCurvature(cost, o, init, &sol.x, &out.evaluations, &budget, deadline);
      } catch (const std::runtime_error& e) {
        out.message = std::string("smoother: ") + e.what();
        return finish();
      }
    }
    std::vector<Eigen::Vector2d> x = points_of(sol.x);
    if (!imposed.met) {
      // No curve within the limit and the clearance from this start (or time ran out):
      // the next attempt, with more clearance weight, starts from another curve.
      const Eigen::Vector2d& at = x[imposed.worst_vertex];
      out.message =
          imposed.timed_out ? fmt::format("time limit reached (max_time_s {} s)", o.max_time_s)
          : imposed.budget_spent
              ? fmt::format(
                    "constrained evaluations spent (max_constrained_evaluations {}): {:.2f} 1/m "
                    "left near ({:.2f}, {:.2f}) m; kept the pruned path",
                    o.max_constrained_evaluations, imposed.worst_kappa, at.x(), at.y())
              : fmt::format(
                    "corner too tight for the curvature limit: {:.2f} 1/m needed near ({:.2f}, "
                    "{:.2f}) m; kept the pruned path",
                    imposed.worst_kappa, at.x(), at.y());
      if (imposed.timed_out || imposed.budget_spent) break;
    } else if (const auto blocked = FirstBlocked(x); !blocked) {
      out.points_m = std::move(x);
      out.smoothed = true;
      out.collision_free = true;
      out.message.clear();
      return finish();
    } else {
      out.message = fmt::format(
          "smoothed path not collision-free: the curve within the curvature limit leaves "
          "the free space near ({:.2f}, {:.2f}) m; kept the pruned path",
          blocked->x(), blocked->y());
    }
    w_clear *= 10.0;
    clearance += 0.1;
    if (std::chrono::steady_clock::now() >= deadline) {
      out.message = fmt::format("time limit reached (max_time_s {} s)", o.max_time_s);
      break;
    }
  }
  return finish();
}

vehicle::ReferenceTrajectory MakeReference(const std::vector<Eigen::Vector2d>& path,
                                           const ReferenceOptions& o, double t0_s,
                                           const std::string& name) {
  ReferenceOptionsSchema().Validate(o);
  // Dense, even samples along the path.
  const std::vector<Eigen::Vector2d> p = Resample(path, 0.05);
  const int n = static_cast<int>(p.size());
  if (n < 2 || (p.back() - p.front()).norm() + (n > 2 ? 1.0 : 0.0) == 0.0) {
    throw std::invalid_argument("reference: the path needs at least 2 distinct points");
  }
  const double length = PolylineLength(p);
  if (length <= 0.0) throw std::invalid_argument("reference: the path has zero length");
  const double h = length / (n - 1);
  // Heading of each segment, unwrapped; curvature at each sample from the heading change.
  std::vector<double> seg_yaw(n - 1);
  for (int i = 0; i + 1 < n; ++i) {
    const Eigen::Vector2d d = p[i + 1] - p[i];
    seg_yaw[i] = std::atan2(d.y(), d.x());
    if (i > 0) {
      double delta = seg_yaw[i] - seg_yaw[i - 1];
      delta = std::remainder(delta, 2.0 * M_PI);
      seg_yaw[i] = seg_yaw[i - 1] + delta;
    }
  }
  std::vector<double> yaw(n), kappa(n, 0.0), s(n), v(n);
  for (int i = 0; i < n; ++i) {
    s[i] = i * h;
    if (i == 0) {
      yaw[i] = seg_yaw[0];
    } else if (i == n - 1) {
      yaw[i] = seg_yaw[n - 2];
    } else {
      yaw[i] = 0.5 * (seg_yaw[i - 1] + seg_yaw[i]);
      kappa[i] = (seg_yaw[i] - seg_yaw[i - 1]) / h;
    }
  }
  if (n > 2) {  // the ends take their neighbour's curvature
    kappa[0] = kappa[1];
    kappa[n - 1] = kappa[n - 2];
  }
  // Smooth the curvature a little (a 5-sample moving average): the discrete path's
  // vertices would otherwise make spikes that the speed profile overreacts to.
  std::vector<double> k2(kappa);
  for (int i = 0; i < n; ++i) {
    double acc = 0.0;
    int cnt = 0;
    for (int j = std::max(0, i - 2); j <= std::min(n - 1, i + 2); ++j, ++cnt) acc += kappa[j];
    k2[i] = acc / cnt;
  }
  kappa.swap(k2);
  for (int i = 0; i < n; ++i) {
    v[i] = o.max_speed_mps;
    if (std::abs(kappa[i]) > 1e-9) {
      v[i] = std::min(v[i], std::sqrt(o.max_lateral_accel_mps2 / std::abs(kappa[i])));
    }
  }
  v[0] = std::min(v[0], o.start_speed_mps);
  for (int i = 0; i + 1 < n; ++i) {
    v[i + 1] = std::min(v[i + 1], std::sqrt(v[i] * v[i] + 2 * o.max_accel_mps2 * h));
  }
  v[n - 1] = std::min(v[n - 1], o.end_speed_mps);
  for (int i = n - 1; i > 0; --i) {
    v[i - 1] = std::min(v[i - 1], std::sqrt(v[i] * v[i] + 2 * o.max_accel_mps2 * h));
  }
  // Time at each sample (constant acceleration between samples).
  std::vector<double> t(n, 0.0);
  for (int i = 0; i + 1 < n; ++i) {
    // Constant acceleration over the sample: dt = 2 h / (v_i + v_i+1). Where both ends
    // are (nearly) at rest, as on a path shorter than one sample from a standstill to a
    // stop, the vehicle still has to speed up and slow down over it: at least
    // sqrt(a h) on average, so dt <= 2 sqrt(h / a) (never a near-infinite time).
    const double vm = std::max(v[i] + v[i + 1], std::sqrt(o.max_accel_mps2 * h));
    t[i + 1] = t[i] + 2 * h / vm;
  }
  // Sample every dt.
  std::vector<vehicle::ReferenceState> out;
  const double t_end = t.back();
  const int steps = static_cast<int>(std::floor(t_end / o.dt_s + 1e-9));
  int seg = 0;
  for (int k = 0; k <= steps + 1; ++k) {
    const double tk = std::min(k * o.dt_s, t_end);
    while (seg + 1 < n - 1 && t[seg + 1] < tk) ++seg;
    const double dt = t[seg + 1] - t[seg];
    const double tau = std::clamp(tk - t[seg], 0.0, dt);
    const double acc = dt > 0 ? (v[seg + 1] - v[seg]) / dt : 0.0;
    // The distance along the sample: constant acceleration; on a sample whose time was
    // floored above (both ends at rest), scaled so that the sample is still covered.
    const double covered = 0.5 * (v[seg] + v[seg + 1]) * dt;
    const double kin = v[seg] * tau + 0.5 * acc * tau * tau;
    const double ds = covered >= h * (1 - 1e-9) ? std::min(h, kin)
                      : covered > 1e-12         ? std::min(h, kin * h / covered)
                      : dt > 0                  ? h * tau / dt
                                                : h;
    const double a = ds / h;
    vehicle::ReferenceState r;
    r.t_s = t0_s + tk;
    r.x_m = (1 - a) * p[seg].x() + a * p[seg + 1].x();
    r.y_m = (1 - a) * p[seg].y() + a * p[seg + 1].y();
    r.yaw_rad = (1 - a) * yaw[seg] + a * yaw[seg + 1];
    r.v_mps = v[seg] + acc * tau;
    r.curvature_inv_m = (1 - a) * kappa[seg] + a * kappa[seg + 1];
    r.omega_radps = r.v_mps * r.curvature_inv_m;
    out.push_back(r);
    if (tk >= t_end) break;
  }
  return vehicle::ReferenceTrajectory(std::move(out), name);
}

}  // namespace strnav::planning
