// Goldfarb-Idnani dual active-set method; see active_set_qp.h for the reference.
// Step labels (1), (2a), (2b), (2c) follow the algorithm statement in Section 3 of
// the paper.
#include "strnav/optimization/active_set_qp.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>

#include <Eigen/Cholesky>

namespace strnav::opt {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
using Clock = std::chrono::steady_clock;

double Seconds(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

// One internal constraint  sign * (scaled row or variable) * x >= b.
struct Constraint {
  int source;  // row index i of A (>= 0) or variable index j (encoded -(j + 1))
  int sign;    // +1: lower side (or equality), -1: upper side
  bool equality;
  double scale;  // 1 / |a_i| for rows, 1 for bounds
  double b;      // right-hand side on the scaled normal
  long key() const { return 2L * source + (sign > 0 ? 0 : 1); }
  bool is_bound() const { return source < 0; }
  int variable() const { return -source - 1; }
};

// Givens rotation (c, s) with [c s; -s c] [a; b] = [h; 0].
inline void Givens(double a, double b, double* c, double* s, double* h) {
  *h = std::hypot(a, b);
  if (*h == 0.0) {
    *c = 1.0;
    *s = 0.0;
  } else {
    *c = a / *h;
    *s = b / *h;
  }
}

}  // namespace

struct ActiveSetQpSolver::Workspace {
  Eigen::LLT<Eigen::MatrixXd> llt;
  Eigen::MatrixXd J;         // n x n, J J' = H^-1, J' N_active = [R; 0]
  Eigen::MatrixXd R;         // n x n, upper triangular in its first q columns
  Eigen::MatrixXd A_scaled;  // m x n, rows of unit norm
  std::vector<Constraint> cons;
  std::vector<int> active;  // constraint indices, in R's column order
  std::vector<char> is_active;
  Eigen::VectorXd u;  // multipliers of the active constraints (size n + 1)
  Eigen::VectorXd x, d, z, r, np;
  int q = 0;
  // Warm start memory: keys of the active inequalities of the last solve.
  std::vector<long> last_active_keys;
  int last_n = -1, last_m = -1;

  int n() const { return static_cast<int>(x.size()); }

  // n_j into np.
  void Normal(int j) {
    const Constraint& c = cons[j];
    if (c.is_bound()) {
      np.setZero();
      np[c.variable()] = c.sign;
    } else {
      np = c.sign * A_scaled.row(c.source).transpose();
    }
  }
  // n_j' x - b_j.
  double Slack(int j, const Eigen::VectorXd& xx) const {
    const Constraint& c = cons[j];
    const double v = c.is_bound() ? xx[c.variable()] : A_scaled.row(c.source).dot(xx);
    return c.sign * v - c.b;
  }

  // (2a): d = J' n_p, z = J2 d2 (primal direction), r = R^-1 d1 (dual direction).
  void StepDirections(int p) {
    const int nn = n();
    const Constraint& c = cons[p];
    if (c.is_bound()) {
      d = c.sign * J.row(c.variable()).transpose();
    } else {
      Normal(p);
      d.noalias() = J.transpose() * np;
    }
    z.noalias() = J.rightCols(nn - q) * d.tail(nn - q);
    r.resize(q);
    if (q > 0) {
      r = R.topLeftCorner(q, q).triangularView<Eigen::Upper>().solve(d.head(q));
    }
  }

  // Adds p as the q-th active constraint, given d = J' n_p (from StepDirections).
  void Add(int p) {
    const int nn = n();
    for (int j = nn - 1; j > q; --j) {
      double c, s, h;
      Givens(d[j - 1], d[j], &c, &s, &h);
      if (s == 0.0) continue;
      d[j - 1] = h;
      d[j] = 0.0;
      for (int i = 0; i < nn; ++i) {
        const double a = J(i, j - 1), b = J(i, j);
        J(i, j - 1) = c * a + s * b;
        J(i, j) = -s * a + c * b;
      }
    }
    R.col(q).head(q + 1) = d.head(q + 1);
    active.push_back(p);
    is_active[p] = 1;
    ++q;
  }

  // Removes the active constraint at position l and restores R's triangularity.
  void Drop(int l) {
    const int nn = n();
    is_active[active[l]] = 0;
    active.erase(active.begin() + l);
    for (int k = l; k < q - 1; ++k) {
      R.col(k).head(k + 2) = R.col(k + 1).head(k + 2);
      u[k] = u[k + 1];
    }
    --q;
    for (int k = l; k < q; ++k) {
      double c, s, h;
      Givens(R(k, k), R(k + 1, k), &c, &s, &h);
      if (s == 0.0) continue;
      for (int col = k; col < q; ++col) {
        const double a = R(k, col), b = R(k + 1, col);
        R(k, col) = c * a + s * b;
        R(k + 1, col) = -s * a + c * b;
      }
      R(k + 1, k) = 0.0;
      for (int i = 0; i < nn; ++i) {
        const double a = J(i, k), b = J(i, k + 1);
        J(i, k) = c * a + s * b;
        J(i, k + 1) = -s * a + c * b;
      }
    }
  }

  // x and u of the equality-constrained problem on the active set, from the factors:
  // w = R^-T b_A, x = J1 w - J2 J2' g, u = R^-1 (w + J1' g).
  void Recompute(const Eigen::VectorXd& g) {
    const int nn = n();
    Eigen::VectorXd w(q);
    for (int k = 0; k < q; ++k) w[k] = cons[active[k]].b;
    if (q > 0) {
      R.topLeftCorner(q, q).triangularView<Eigen::Upper>().transpose().solveInPlace(w);
    }
    const Eigen::VectorXd Jtg = J.transpose() * g;
    x.noalias() = -J.rightCols(nn - q) * Jtg.tail(nn - q);
    if (q > 0) {
      x.noalias() += J.leftCols(q) * w;
      u.head(q) = R.topLeftCorner(q, q).triangularView<Eigen::Upper>().solve(w + Jtg.head(q));
    }
  }
};

ActiveSetQpSolver::ActiveSetQpSolver() : ws_(std::make_unique<Workspace>()) {}
ActiveSetQpSolver::~ActiveSetQpSolver() = default;

void ActiveSetQpSolver::Reset() {
  ws_->last_active_keys.clear();
  ws_->last_n = ws_->last_m = -1;
}

Error ActiveSetQpSolver::Solve(const QpProblem& problem, const QpOptions& options,
                               QpSolution* solution) {
  const auto t_start = Clock::now();
  if (Error e = Validate(problem, options); !e.ok()) return e;
  Workspace& w = *ws_;
  const int n = problem.num_variables();
  const int m = problem.num_rows();
  const double tol = options.feasibility_tol;

  QpSolution& sol = *solution;
  sol.summary = QpSummary{};
  sol.summary.backend = Name();
  sol.y_a.setZero(m);
  sol.y_x.setZero(n);

  // ---- setup: factorize H, scale rows, build the constraint list --------------
  w.llt.compute(problem.H);
  bool convex = w.llt.info() == Eigen::Success;
  if (convex) {
    const auto diag = w.llt.matrixLLT().diagonal();  // of L (no n x n copy)
    convex = diag.minCoeff() > 1e-7 * std::max(1.0, diag.maxCoeff());
  }
  auto finish = [&](SolveStatus status, Clock::time_point t_setup, int iterations) {
    sol.summary.status = status;
    sol.summary.iterations = iterations;
    sol.summary.setup_time_s = Seconds(t_start, t_setup);
    sol.summary.solve_time_s = Seconds(t_setup, Clock::now());
    return Error::Ok();
  };
  if (!convex) {
    sol.z = Eigen::VectorXd::Zero(n);
    return finish(SolveStatus::kNonConvex, Clock::now(), 0);
  }

  w.x.resize(n);
  w.d.resize(n);
  w.z.resize(n);
  w.np.resize(n);
  w.u.setZero(n + 1);
  w.R.setZero(n, n);
  // J = L^-T (upper triangular) is needed only once a constraint is added; an MPC
  // whose bounds are all inactive never pays for it.
  bool have_j = false;
  auto ensure_j = [&] {
    if (have_j) return;
    w.J.setIdentity(n, n);
    w.llt.matrixU().solveInPlace(w.J);
    have_j = true;
  };
  w.A_scaled.resize(m, n);
  w.cons.clear();
  w.active.clear();
  w.q = 0;

  bool trivially_infeasible = false;
  auto add_pair = [&](int source, double lo, double hi, double scale) {
    const bool has_lo = std::isfinite(lo), has_hi = std::isfinite(hi);
    if (has_lo && has_hi && hi - lo <= tol * (1.0 + std::abs(lo))) {
      w.cons.push_back({source, +1, true, scale, 0.5 * (lo + hi) * scale});
      return;
    }
    if (has_lo) w.cons.push_back({source, +1, false, scale, lo * scale});
    if (has_hi) w.cons.push_back({source, -1, false, scale, -hi * scale});
  };
  for (int i = 0; i < m; ++i) {
    const double norm = problem.A.row(i).norm();
    const double lo = problem.lower_a[i], hi = problem.upper_a[i];
    if (norm == 0.0) {  // 0 in [lo, hi] or never
      if (lo > tol || hi < -tol) trivially_infeasible = true;
      w.A_scaled.row(i).setZero();
      continue;
    }
    w.A_scaled.row(i) = problem.A.row(i) / norm;
    add_pair(i, lo, hi, 1.0 / norm);
  }
  if (problem.has_variable_bounds()) {
    for (int j = 0; j < n; ++j) add_pair(-(j + 1), problem.lower_x[j], problem.upper_x[j], 1.0);
  }
  const int p_total = static_cast<int>(w.cons.size());
  w.is_active.assign(p_total, 0);
  const auto t_setup = Clock::now();

  if (trivially_infeasible) {
    sol.z = Eigen::VectorXd::Zero(n);
    return finish(SolveStatus::kInfeasible, t_setup, 0);
  }

  // Unconstrained minimum x = -H^-1 g.
  const Eigen::VectorXd& g = problem.g;
  w.x = -w.llt.solve(g);

  int iterations = 0;
  const double deadline = options.time_limit_s;
  auto out_of_time = [&]() {
    return std::isfinite(deadline) && Seconds(t_start, Clock::now()) > deadline;
  };
  // A normal is dependent on the active ones when its component orthogonal to them
  // (in the H^-1 metric) is this small relative to its length.
  constexpr double kDependentTol = 1e-11;
  auto dependent = [&]() {
    return w.d.tail(n - w.q).norm() <= kDependentTol * std::max(1.0, w.d.norm());
  };

  // Forces p active along the minimizing direction whatever the sign of its slack
  // (equalities; warm-start constraints). Returns 1 if added, 0 if p is dependent.
  auto forced_step = [&](int p) -> int {
    ensure_j();
    w.StepDirections(p);
    if (w.q >= n || dependent()) return 0;
    const double dn2 = w.d.tail(n - w.q).squaredNorm();  // = z' n_p
    const double t = -w.Slack(p, w.x) / dn2;
    w.x += t * w.z;
    for (int k = 0; k < w.q; ++k) w.u[k] -= t * w.r[k];
    w.u[w.q] = t;
    w.Add(p);
    return 1;
  };

  // ---- equality constraints first --------------------------------------------
  for (int p = 0; p < p_total; ++p) {
    if (!w.cons[p].equality) continue;
    ++iterations;
    if (forced_step(p) == 0 && std::abs(w.Slack(p, w.x)) > tol * (1.0 + std::abs(w.cons[p].b))) {
      sol.z = w.x;
      return finish(SolveStatus::kInfeasible, t_setup, iterations);
    }
  }

  // ---- warm start: re-activate the previous active inequalities ---------------
  const bool warm =
      options.warm_start && w.last_n == n && w.last_m == m && !w.last_active_keys.empty();
  if (warm) {
    std::map<long, int> by_key;
    for (int p = 0; p < p_total; ++p) {
      if (!w.cons[p].equality) by_key[w.cons[p].key()] = p;
    }
    for (long key : w.last_active_keys) {
      auto it = by_key.find(key);
      if (it == by_key.end() || w.is_active[it->second]) continue;
      forced_step(it->second);
    }
    // Drop constraints whose multiplier came out negative until the pair (x, A) is
    // dual feasible, recomputing the equality-constrained solution each time.
    for (;;) {
      int worst = -1;
      double worst_u = -1e-12;
      for (int k = 0; k < w.q; ++k) {
        if (!w.cons[w.active[k]].equality && w.u[k] < worst_u) {
          worst_u = w.u[k];
          worst = k;
        }
      }
      if (worst < 0) break;
      ensure_j();
      w.Drop(worst);
      w.Recompute(g);
    }
    sol.summary.warm_started = true;
  }

  // ---- main loop of the dual method ---------------------------------------------
  SolveStatus status = SolveStatus::kSolved;
  for (;;) {
    // (1) Most violated inactive constraint.
    int p = -1;
    double s_min = -tol;
    for (int j = 0; j < p_total; ++j) {
      if (w.is_active[j] || w.cons[j].equality) continue;
      const double s = w.Slack(j, w.x);
      if (s < s_min) {
        s_min = s;
        p = j;
      }
    }
    if (p < 0) break;    // x is feasible: optimal
    double u_new = 0.0;  // multiplier of p while it is being added
    // (2) Step until p is satisfied (full step) or the dual blocks (partial steps).
    for (;;) {
      if (iterations >= options.max_iterations) {
        status = SolveStatus::kMaxIterations;
        break;
      }
      if (out_of_time()) {
        status = SolveStatus::kTimeLimit;
        break;
      }
      ++iterations;
      ensure_j();
      w.StepDirections(p);  // (2a)
      // (2b) partial step t1: largest step keeping active inequality multipliers >= 0.
      double t1 = kInf;
      int k_drop = -1;
      for (int k = 0; k < w.q; ++k) {
        if (w.cons[w.active[k]].equality) continue;
        if (w.r[k] > 1e-14) {
          const double t = w.u[k] / w.r[k];
          if (t < t1) {
            t1 = t;
            k_drop = k;
          }
        }
      }
      // Full step t2: the step that makes p active.
      const bool dep = w.q >= n || dependent();
      const double s_p = w.Slack(p, w.x);
      const double t2 = dep ? kInf : -s_p / w.d.tail(n - w.q).squaredNorm();
      // (2c)
      if (!std::isfinite(t1) && !std::isfinite(t2)) {
        status = SolveStatus::kInfeasible;
        break;
      }
      if (!std::isfinite(t2)) {  // dual step only, then drop
        for (int k = 0; k < w.q; ++k) w.u[k] -= t1 * w.r[k];
        u_new += t1;
        w.Drop(k_drop);
        continue;
      }
      const double t = std::min(t1, t2);
      w.x += t * w.z;
      for (int k = 0; k < w.q; ++k) w.u[k] -= t * w.r[k];
      u_new += t;
      if (t2 <= t1) {  // full step: p becomes active
        w.Add(p);
        w.u[w.q - 1] = u_new;
        break;
      }
      w.Drop(k_drop);
    }
    if (status != SolveStatus::kSolved) break;
  }

  // Polish: the exact equality-constrained solution on the final active set.
  if (status == SolveStatus::kSolved && w.q > 0) w.Recompute(g);

  // Remember the active inequalities for the next warm start.
  w.last_active_keys.clear();
  for (int k = 0; k < w.q; ++k) {
    if (!w.cons[w.active[k]].equality) w.last_active_keys.push_back(w.cons[w.active[k]].key());
  }
  w.last_n = n;
  w.last_m = m;

  // Multipliers of the problem as given (stationarity H z + g + A'y_a + y_x = 0).
  sol.z = w.x;
  for (int k = 0; k < w.q; ++k) {
    const Constraint& c = w.cons[w.active[k]];
    const double y = -w.u[k] * c.sign * c.scale;
    if (c.is_bound()) {
      sol.y_x[c.variable()] += y;
    } else {
      sol.y_a[c.source] += y;
    }
  }
  sol.summary.active_constraints = w.q;
  sol.summary.objective = problem.Objective(sol.z);
  KktResidual(problem, sol, &sol.summary);
  return finish(status, t_setup, iterations);
}

}  // namespace strnav::opt
