// The general nonlinear program shared by the NLP backends (Ipopt, NLopt).
//
//   minimize    f(x)
//   subject to  c_lower <= c(x) <= c_upper     (m constraints; equal bounds = equality)
//               x_lower <=   x  <= x_upper     (n variables)
//
// The problem is data: sizes, bounds, a starting point and callbacks. Derivatives
// are the user's: the gradient of f, the constraint Jacobian in sparse triplet form
// (fixed structure), and optionally the Hessian of the Lagrangian
//   sigma * Hess f(x) + sum_i lambda_i Hess c_i(x)
// as its lower triangle in triplet form. Without a Hessian, Ipopt uses L-BFGS.
// A callback returns false when it cannot evaluate at x; the solver then reports
// SolveStatus::kEvaluationError or backs off (Ipopt does).
#pragma once

#include <functional>
#include <limits>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "strnav/optimization/qp_problem.h"  // BackendOption
#include "strnav/optimization/status.h"

namespace strnav::opt {

using ConstVectorRef = Eigen::Ref<const Eigen::VectorXd>;
using VectorRef = Eigen::Ref<Eigen::VectorXd>;

struct NlpProblem {
  Eigen::VectorXd x_lower, x_upper;  ///< n, may be -+inf
  Eigen::VectorXd c_lower, c_upper;  ///< m, may be -+inf
  Eigen::VectorXd x0;                ///< n, starting point (finite)
  /// Optional starting multipliers for a warm start (NlpOptions::warm_start), as
  /// NlpSolution::lambda (m) and bound_multipliers (n), e.g. a previous solution's
  /// shifted along a receding horizon. Empty: the backend's last solution's, if any.
  Eigen::VectorXd lambda0, bound_multipliers0;

  /// f(x). Required.
  std::function<bool(const ConstVectorRef& x, double* f)> objective;
  /// grad f(x) into an n-vector. Required.
  std::function<bool(const ConstVectorRef& x, VectorRef grad)> gradient;
  /// c(x) into an m-vector. Required when m > 0.
  std::function<bool(const ConstVectorRef& x, VectorRef c)> constraints;
  /// Jacobian of c: structure (row, col) pairs, and values in the same order.
  std::vector<int> jacobian_rows, jacobian_cols;
  std::function<bool(const ConstVectorRef& x, VectorRef values)> jacobian;
  /// Optional Hessian of the Lagrangian, lower triangle (row >= col).
  std::vector<int> hessian_rows, hessian_cols;
  std::function<bool(const ConstVectorRef& x, double sigma, const ConstVectorRef& lambda,
                     VectorRef values)>
      hessian;

  int num_variables() const { return static_cast<int>(x0.size()); }
  int num_constraints() const { return static_cast<int>(c_lower.size()); }
  bool has_hessian() const { return static_cast<bool>(hessian); }
};

struct NlpOptions {
  int max_iterations = 3000;                                      ///< >= 1
  double time_limit_s = std::numeric_limits<double>::infinity();  ///< > 0
  double tolerance = 1e-8;             ///< convergence tolerance, in (0, 1)
  double constraint_tolerance = 1e-8;  ///< accepted constraint violation, in (0, 1)
  /// Backend algorithm where there is a choice: NLopt's ("slsqp", "cobyla",
  /// "bobyqa", "neldermead", "sbplx", "crs2", "direct", "isres", "mma", "lbfgs", or an
  /// NLopt name such as "LN_BOBYQA"). Ignored by Ipopt.
  std::string algorithm = "slsqp";
  /// Seed of the backend's random choices (NLopt's global algorithms).
  unsigned seed = 42;
  /// Ipopt warm start (warm_start_init_point): start from x0 and the multipliers of
  /// the problem (lambda0, bound_multipliers0) or else of the previous solve, when
  /// the sizes match; with a small initial barrier parameter (mu_init 1e-6) and
  /// bound pushes (1e-9), so that a start near the optimum is not pushed away from it.
  bool warm_start = false;
  std::vector<BackendOption> backend_options;
};

Error Validate(const NlpProblem& problem);
Error Validate(const NlpOptions& options);

struct NlpSummary {
  SolveStatus status = SolveStatus::kNotSolved;
  std::string backend;
  int iterations = 0;
  int function_evaluations = 0;
  double objective = 0.0;
  double constraint_violation = 0.0;  ///< largest violation of c or x bounds
  double dual_residual = 0.0;         ///< backend's dual infeasibility (NaN if none)
  double setup_time_s = 0.0;
  double solve_time_s = 0.0;
  std::string backend_message;  ///< the backend's own status text

  std::string BriefReport() const;
};

struct NlpSolution {
  Eigen::VectorXd x;
  /// m constraint multipliers (zeros if the backend has none); with the Lagrangian
  /// f + lambda' c, lambda_i > 0 where the upper bound of c_i is active.
  Eigen::VectorXd lambda;
  /// n multipliers of the variable bounds, > 0 at an active upper bound, < 0 at a lower.
  Eigen::VectorXd bound_multipliers;
  NlpSummary summary;
};

/// Largest violation of the variable bounds and of c_lower <= c(x) <= c_upper
/// (+inf when c cannot be evaluated).
double ConstraintViolation(const NlpProblem& problem, const Eigen::VectorXd& x);

class NlpSolver {
 public:
  virtual ~NlpSolver() = default;
  virtual std::string Name() const = 0;
  /// As QpSolver::Solve: an error for invalid input, otherwise a status.
  virtual Error Solve(const NlpProblem& problem, const NlpOptions& options,
                      NlpSolution* solution) = 0;
  virtual void Reset() {}
};

}  // namespace strnav::opt
