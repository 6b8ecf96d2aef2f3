// The dense convex quadratic program shared by all QP backends.
//
//   minimize    0.5 z' H z + g' z
//   subject to  lower_a <= A z <= upper_a      (m rows; equal bounds = equality)
//               lower_x <=   z <= upper_x      (n variables)
//
// Bounds may be +-infinity (std::numeric_limits<double>::infinity()). Empty
// lower_x/upper_x mean "no variable bounds"; A may have zero rows.
//
// Multiplier convention (the same on every backend): one multiplier per row and per
// variable, with stationarity  H z + g + A' y_a + y_x = 0;  y > 0 means the upper
// bound is active, y < 0 the lower one, y = 0 inactive.
#pragma once

#include <limits>
#include <string>
#include <utility>
#include <variant>
#include <vector>

#include <Eigen/Core>

#include "strnav/optimization/status.h"

namespace strnav::opt {

struct QpProblem {
  Eigen::MatrixXd H;        ///< n x n, symmetric positive (semi)definite
  Eigen::VectorXd g;        ///< n
  Eigen::MatrixXd A;        ///< m x n, m >= 0
  Eigen::VectorXd lower_a;  ///< m, may be -inf
  Eigen::VectorXd upper_a;  ///< m, may be +inf
  Eigen::VectorXd lower_x;  ///< n or empty, may be -inf
  Eigen::VectorXd upper_x;  ///< n or empty, may be +inf

  int num_variables() const { return static_cast<int>(g.size()); }
  int num_rows() const { return static_cast<int>(A.rows()); }
  bool has_variable_bounds() const { return lower_x.size() > 0 || upper_x.size() > 0; }

  /// 0.5 z'Hz + g'z.
  double Objective(const Eigen::VectorXd& z) const;
};

/// A backend-specific option passed through unchanged (e.g. Ipopt's
/// `{"mu_strategy", "adaptive"}`). A backend rejects names it does not know.
struct BackendOption {
  std::string name;
  std::variant<int, double, std::string> value;
};

struct QpOptions {
  /// Upper bound on iterations (active-set changes for the active-set solver,
  /// interior-point iterations for Ipopt). Must be >= 1.
  int max_iterations = 1000;
  /// Wall-clock budget for one solve in seconds; > 0, may be +inf.
  double time_limit_s = std::numeric_limits<double>::infinity();
  /// Constraint violation accepted as satisfied (on unit-norm rows). In (0, 1).
  double feasibility_tol = 1e-9;
  /// Relative tolerance of the symmetry check on H, |H - H'| <= tol (1 + |H|). > 0.
  double symmetry_tol = 1e-9;
  /// Start from the previous solve's active set (active set) or point (Ipopt) when
  /// the problem has the same dimensions.
  bool warm_start = true;
  /// Options handed to the backend as they are.
  std::vector<BackendOption> backend_options;
};

/// Checks every field of a problem. The message names the field and the value.
Error Validate(const QpProblem& problem, const QpOptions& options = {});
/// Checks the options alone.
Error Validate(const QpOptions& options);

struct QpSummary {
  SolveStatus status = SolveStatus::kNotSolved;
  std::string backend;
  int iterations = 0;
  double objective = 0.0;
  double primal_residual = 0.0;  ///< largest bound violation
  double dual_residual = 0.0;    ///< |H z + g + A'y_a + y_x|_inf
  double complementarity = 0.0;  ///< largest |y| * distance to the bound it sits on
  int active_constraints = 0;    ///< rows and bounds with y != 0 (or forced equalities)
  bool warm_started = false;
  double setup_time_s = 0.0;
  double solve_time_s = 0.0;

  /// One line: backend, status, iterations, objective, residuals, times.
  std::string BriefReport() const;
};

struct QpSolution {
  Eigen::VectorXd z;    ///< n
  Eigen::VectorXd y_a;  ///< m, multipliers of the rows of A
  Eigen::VectorXd y_x;  ///< n, multipliers of the variable bounds (zeros if none)
  QpSummary summary;
};

/// KKT residuals of (z, y_a, y_x) for `problem`, the same measure for every backend:
/// primal violation, stationarity and complementarity/sign (fills the three residual
/// fields of `summary`) and returns their maximum.
double KktResidual(const QpProblem& problem, const QpSolution& solution, QpSummary* summary);

/// A QP backend. Solvers hold state between solves (factorizations, the last active
/// set for warm starts), so one instance per problem stream; not thread-safe.
class QpSolver {
 public:
  virtual ~QpSolver() = default;
  /// The name it is registered under ("active_set", "ipopt", ...).
  virtual std::string Name() const = 0;
  /// Solves `problem`. Returns an error (and leaves `solution` untouched) when the
  /// problem or the options are invalid; otherwise fills `solution`, whose
  /// summary.status tells the outcome.
  virtual Error Solve(const QpProblem& problem, const QpOptions& options, QpSolution* solution) = 0;
  /// Forgets the warm-start state.
  virtual void Reset() {}
};

}  // namespace strnav::opt
