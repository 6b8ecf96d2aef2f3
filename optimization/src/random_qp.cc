#include "strnav/optimization/random_qp.h"

#include <algorithm>
#include <limits>
#include <numeric>

namespace strnav::opt {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

struct Draw {
  std::mt19937_64& rng;
  double Normal() { return std::normal_distribution<double>(0.0, 1.0)(rng); }
  double Uniform(double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng); }
  int Int(int a, int b) { return std::uniform_int_distribution<int>(a, b)(rng); }
  bool Chance(double p) { return Uniform(0.0, 1.0) < p; }
  Eigen::MatrixXd Gaussian(int r, int c) {
    Eigen::MatrixXd m(r, c);
    for (int j = 0; j < c; ++j)
      for (int i = 0; i < r; ++i) m(i, j) = Normal();
    return m;
  }
};

Eigen::MatrixXd RandomHessian(Draw& d, int n) {
  const Eigen::MatrixXd M = d.Gaussian(n, n);
  Eigen::MatrixXd H = M * M.transpose() / n + 0.1 * Eigen::MatrixXd::Identity(n, n);
  return 0.5 * (H + H.transpose());
}

// Rows and bounds around a point x0 (which satisfies them all).
void BoundsAround(Draw& d, const Eigen::VectorXd& x0, QpProblem* p) {
  const int n = static_cast<int>(x0.size());
  const int m = d.Int(n / 2, 2 * n);
  p->A = d.Gaussian(m, n);
  p->lower_a.resize(m);
  p->upper_a.resize(m);
  int equalities = 0;
  for (int i = 0; i < m; ++i) {
    const double v = p->A.row(i).dot(x0);
    if (equalities < n / 4 && d.Chance(0.08)) {
      p->lower_a[i] = p->upper_a[i] = v;
      ++equalities;
      continue;
    }
    p->lower_a[i] = d.Chance(0.2) ? -kInf : v - d.Uniform(0.1, 1.0);
    p->upper_a[i] = d.Chance(0.2) ? kInf : v + d.Uniform(0.1, 1.0);
  }
  p->lower_x.resize(n);
  p->upper_x.resize(n);
  for (int j = 0; j < n; ++j) {
    p->lower_x[j] = d.Chance(0.1) ? -kInf : x0[j] - d.Uniform(0.5, 2.0);
    p->upper_x[j] = d.Chance(0.1) ? kInf : x0[j] + d.Uniform(0.5, 2.0);
  }
}

// Appends one row to p.
void AppendRow(QpProblem* p, const Eigen::RowVectorXd& a, double lo, double hi) {
  const Eigen::Index m = p->A.rows();
  p->A.conservativeResize(m + 1, a.size());
  p->A.row(m) = a;
  p->lower_a.conservativeResize(m + 1);
  p->upper_a.conservativeResize(m + 1);
  p->lower_a[m] = lo;
  p->upper_a[m] = hi;
}

RandomQp Feasible(Draw& d, int n) {
  RandomQp q;
  q.kind = RandomQpKind::kFeasible;
  q.expected_status = SolveStatus::kSolved;
  q.problem.H = RandomHessian(d, n);
  q.problem.g = 3.0 * d.Gaussian(n, 1);
  Eigen::VectorXd x0 = d.Gaussian(n, 1);
  BoundsAround(d, x0, &q.problem);
  return q;
}

RandomQp Infeasible(Draw& d, int n) {
  RandomQp q = Feasible(d, n);
  q.kind = RandomQpKind::kInfeasible;
  q.expected_status = SolveStatus::kInfeasible;
  QpProblem& p = q.problem;
  if (d.Chance(0.25)) {
    // Two equalities on parallel rows with different right-hand sides.
    const Eigen::RowVectorXd a = d.Gaussian(1, n);
    const double v = d.Normal();
    AppendRow(&p, a, v, v);
    const double s = d.Uniform(0.5, 2.0);
    AppendRow(&p, s * a, s * v + d.Uniform(0.05, 0.5), s * v + d.Uniform(0.05, 0.5) + 0.5);
    return q;
  }
  // sum_k w_k a_k' z <= sum_k w_k u_k for all feasible z; demand more than that.
  std::vector<int> upper_rows;
  for (int i = 0; i < p.A.rows(); ++i) {
    if (std::isfinite(p.upper_a[i])) upper_rows.push_back(i);
  }
  std::shuffle(upper_rows.begin(), upper_rows.end(), d.rng);
  const int k = std::min<int>(static_cast<int>(upper_rows.size()), d.Int(2, 4));
  Eigen::RowVectorXd a = Eigen::RowVectorXd::Zero(n);
  double bound = 0.0;
  for (int t = 0; t < k; ++t) {
    const double w = d.Uniform(0.2, 1.5);
    a += w * p.A.row(upper_rows[t]);
    bound += w * p.upper_a[upper_rows[t]];
  }
  if (k == 0) {  // no finite upper row: use a variable bound instead
    a.setZero();
    a[0] = 1.0;
    if (!std::isfinite(p.upper_x[0])) {
      p.upper_x[0] = std::isfinite(p.lower_x[0]) ? p.lower_x[0] + 1.0 : 1.0;
    }
    bound = p.upper_x[0];
  }
  const double margin = d.Uniform(0.05, 0.5) * std::max(1.0, a.norm());
  AppendRow(&p, a, bound + margin, d.Chance(0.5) ? kInf : bound + margin + 1.0);
  // Shuffle the rows so that the contradiction is not always last.
  const Eigen::Index m = p.A.rows();
  std::vector<int> perm(m);
  std::iota(perm.begin(), perm.end(), 0);
  std::shuffle(perm.begin(), perm.end(), d.rng);
  QpProblem shuffled = p;
  for (Eigen::Index i = 0; i < m; ++i) {
    shuffled.A.row(i) = p.A.row(perm[i]);
    shuffled.lower_a[i] = p.lower_a[perm[i]];
    shuffled.upper_a[i] = p.upper_a[perm[i]];
  }
  p = std::move(shuffled);
  return q;
}

RandomQp Known(Draw& d, int n, bool degenerate) {
  RandomQp q;
  q.kind = degenerate ? RandomQpKind::kDegenerate : RandomQpKind::kKnownSolution;
  q.expected_status = SolveStatus::kSolved;
  QpProblem& p = q.problem;
  p.H = RandomHessian(d, n);
  const Eigen::VectorXd xs = d.Gaussian(n, 1);
  q.known_solution = xs;
  const int m = d.Int(n / 2, 2 * n);
  p.A = d.Gaussian(m, n);
  p.lower_a.resize(m);
  p.upper_a.resize(m);
  Eigen::VectorXd y_a = Eigen::VectorXd::Zero(m);
  Eigen::VectorXd y_x = Eigen::VectorXd::Zero(n);
  // At most n - 1 independent active rows and bounds together.
  const int active_rows = d.Int(1, std::max(1, std::min(m, n / 2)));
  const int active_bounds = d.Int(0, std::max(0, n - 1 - active_rows) / 2);
  std::vector<int> tight_upper, tight_lower;  // active rows by side
  for (int i = 0; i < m; ++i) {
    const double v = p.A.row(i).dot(xs);
    if (i < active_rows) {
      const double lambda = (degenerate && d.Chance(0.3)) ? 0.0 : d.Uniform(0.1, 2.0);
      if (d.Chance(0.15)) {  // equality, multiplier of either sign
        p.lower_a[i] = p.upper_a[i] = v;
        y_a[i] = d.Chance(0.5) ? lambda : -lambda;
      } else if (d.Chance(0.5)) {
        p.upper_a[i] = v;
        p.lower_a[i] = d.Chance(0.3) ? -kInf : v - d.Uniform(0.5, 2.0);
        y_a[i] = lambda;
        tight_upper.push_back(i);
      } else {
        p.lower_a[i] = v;
        p.upper_a[i] = d.Chance(0.3) ? kInf : v + d.Uniform(0.5, 2.0);
        y_a[i] = -lambda;
        tight_lower.push_back(i);
      }
    } else {
      p.lower_a[i] = d.Chance(0.2) ? -kInf : v - d.Uniform(0.1, 1.5);
      p.upper_a[i] = d.Chance(0.2) ? kInf : v + d.Uniform(0.1, 1.5);
    }
  }
  p.lower_x.resize(n);
  p.upper_x.resize(n);
  for (int j = 0; j < n; ++j) {
    p.lower_x[j] = xs[j] - d.Uniform(0.5, 2.0);
    p.upper_x[j] = xs[j] + d.Uniform(0.5, 2.0);
    if (j < active_bounds) {
      const double lambda = (degenerate && d.Chance(0.3)) ? 0.0 : d.Uniform(0.1, 2.0);
      if (d.Chance(0.5)) {
        p.upper_x[j] = xs[j];
        y_x[j] = lambda;
      } else {
        p.lower_x[j] = xs[j];
        y_x[j] = -lambda;
      }
    }
  }
  if (degenerate) {
    // Dependent active rows, tight at x*, with zero multipliers.
    for (const std::vector<int>* side : {&tight_upper, &tight_lower}) {
      if (side->empty()) continue;
      const bool upper = side == &tight_upper;
      const int i = (*side)[d.Int(0, static_cast<int>(side->size()) - 1)];
      const double s = d.Uniform(0.5, 2.0);
      const double v = s * p.A.row(i).dot(xs);
      AppendRow(&p, s * p.A.row(i), upper ? -kInf : v, upper ? v : kInf);  // scaled copy
      if (side->size() >= 2) {
        const int j = (*side)[d.Int(0, static_cast<int>(side->size()) - 1)];
        const Eigen::RowVectorXd a =
            d.Uniform(0.2, 1.0) * p.A.row(i) + d.Uniform(0.2, 1.0) * p.A.row(j);
        const double w = a.dot(xs);
        AppendRow(&p, a, upper ? w - 1.0 : w, upper ? w : w + 1.0);
      }
    }
    y_a.conservativeResize(p.A.rows());
    y_a.tail(p.A.rows() - m).setZero();
  }
  p.g = -(p.H * xs + p.A.transpose() * y_a + y_x);
  return q;
}

}  // namespace

const char* ToString(RandomQpKind kind) {
  switch (kind) {
    case RandomQpKind::kFeasible:
      return "feasible";
    case RandomQpKind::kKnownSolution:
      return "known_solution";
    case RandomQpKind::kDegenerate:
      return "degenerate";
    case RandomQpKind::kInfeasible:
      return "infeasible";
  }
  return "unknown";
}

RandomQp GenerateRandomQp(int n, RandomQpKind kind, std::mt19937_64& rng) {
  Draw d{rng};
  switch (kind) {
    case RandomQpKind::kFeasible:
      return Feasible(d, n);
    case RandomQpKind::kInfeasible:
      return Infeasible(d, n);
    case RandomQpKind::kKnownSolution:
      return Known(d, n, false);
    case RandomQpKind::kDegenerate:
      return Known(d, n, true);
  }
  return Feasible(d, n);
}

}  // namespace strnav::opt
