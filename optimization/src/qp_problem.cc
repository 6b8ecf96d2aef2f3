#include "strnav/optimization/qp_problem.h"

#include <cmath>
#include <sstream>

#include <fmt/format.h>

#include "validation.h"

namespace strnav::opt {

const char* ToString(SolveStatus status) {
  switch (status) {
    case SolveStatus::kSolved:
      return "solved";
    case SolveStatus::kMaxIterations:
      return "max_iterations";
    case SolveStatus::kTimeLimit:
      return "time_limit";
    case SolveStatus::kInfeasible:
      return "infeasible";
    case SolveStatus::kNonConvex:
      return "non_convex";
    case SolveStatus::kEvaluationError:
      return "evaluation_error";
    case SolveStatus::kNumericalError:
      return "numerical_error";
    case SolveStatus::kNotSolved:
      return "not_solved";
  }
  return "unknown";
}

const char* ToString(ErrorCode code) {
  switch (code) {
    case ErrorCode::kOk:
      return "ok";
    case ErrorCode::kDimensionMismatch:
      return "dimension_mismatch";
    case ErrorCode::kNonFinite:
      return "non_finite";
    case ErrorCode::kInvalidBounds:
      return "invalid_bounds";
    case ErrorCode::kNotSymmetric:
      return "not_symmetric";
    case ErrorCode::kInvalidOption:
      return "invalid_option";
    case ErrorCode::kMissingFunction:
      return "missing_function";
    case ErrorCode::kInvalidStructure:
      return "invalid_structure";
    case ErrorCode::kUnknownBackend:
      return "unknown_backend";
    case ErrorCode::kBackendFailure:
      return "backend_failure";
  }
  return "unknown";
}

double QpProblem::Objective(const Eigen::VectorXd& z) const {
  return 0.5 * z.dot(H * z) + g.dot(z);
}

namespace {

Error Fail(ErrorCode code, std::string message) { return {code, std::move(message)}; }

// First non-finite entry of a matrix, or an OK error.
Error CheckFinite(const Eigen::MatrixXd& m, const char* name) {
  for (Eigen::Index j = 0; j < m.cols(); ++j) {
    for (Eigen::Index i = 0; i < m.rows(); ++i) {
      if (!std::isfinite(m(i, j))) {
        return Fail(ErrorCode::kNonFinite,
                    fmt::format("{}({}, {}) = {} is not finite", name, i, j, m(i, j)));
      }
    }
  }
  return Error::Ok();
}

Error CheckFinite(const Eigen::VectorXd& v, const char* name) {
  for (Eigen::Index i = 0; i < v.size(); ++i) {
    if (!std::isfinite(v[i])) {
      return Fail(ErrorCode::kNonFinite, fmt::format("{}[{}] = {} is not finite", name, i, v[i]));
    }
  }
  return Error::Ok();
}

}  // namespace

// Bounds: NaN never, lower may be -inf, upper +inf, lower <= upper. Shared with NLPs.
Error CheckBounds(const Eigen::VectorXd& lo, const Eigen::VectorXd& hi, const char* lo_name,
                  const char* hi_name) {
  for (Eigen::Index i = 0; i < lo.size(); ++i) {
    if (std::isnan(lo[i]) || lo[i] == std::numeric_limits<double>::infinity()) {
      return Fail(ErrorCode::kNonFinite,
                  fmt::format("{}[{}] = {} is not a lower bound", lo_name, i, lo[i]));
    }
    if (std::isnan(hi[i]) || hi[i] == -std::numeric_limits<double>::infinity()) {
      return Fail(ErrorCode::kNonFinite,
                  fmt::format("{}[{}] = {} is not an upper bound", hi_name, i, hi[i]));
    }
    if (lo[i] > hi[i]) {
      return Fail(ErrorCode::kInvalidBounds,
                  fmt::format("{}[{}] = {} > {}[{}] = {}", lo_name, i, lo[i], hi_name, i, hi[i]));
    }
  }
  return Error::Ok();
}

Error CheckSize(Eigen::Index actual, Eigen::Index expected, const char* name, const char* what) {
  if (actual == expected) return Error::Ok();
  return Fail(ErrorCode::kDimensionMismatch,
              fmt::format("{} has size {}, expected {} ({})", name, actual, expected, what));
}

Error Validate(const QpOptions& o) {
  if (o.max_iterations < 1) {
    return Fail(ErrorCode::kInvalidOption,
                fmt::format("max_iterations = {} must be >= 1", o.max_iterations));
  }
  if (!(o.time_limit_s > 0.0)) {
    return Fail(ErrorCode::kInvalidOption,
                fmt::format("time_limit_s = {} must be > 0", o.time_limit_s));
  }
  if (!(o.feasibility_tol > 0.0 && o.feasibility_tol < 1.0)) {
    return Fail(ErrorCode::kInvalidOption,
                fmt::format("feasibility_tol = {} must be in (0, 1)", o.feasibility_tol));
  }
  if (!(o.symmetry_tol > 0.0 && std::isfinite(o.symmetry_tol))) {
    return Fail(ErrorCode::kInvalidOption,
                fmt::format("symmetry_tol = {} must be finite and > 0", o.symmetry_tol));
  }
  for (const BackendOption& b : o.backend_options) {
    if (b.name.empty()) return Fail(ErrorCode::kInvalidOption, "backend_options: empty name");
  }
  return Error::Ok();
}

Error Validate(const QpProblem& p, const QpOptions& options) {
  if (Error e = Validate(options); !e.ok()) return e;
  const Eigen::Index n = p.g.size();
  if (n == 0) return Fail(ErrorCode::kDimensionMismatch, "g is empty: the QP has no variables");
  if (p.H.rows() != n || p.H.cols() != n) {
    return Fail(
        ErrorCode::kDimensionMismatch,
        fmt::format("H is {}x{}, expected {}x{} (the size of g)", p.H.rows(), p.H.cols(), n, n));
  }
  const Eigen::Index m = p.A.rows();
  if (m > 0 && p.A.cols() != n) {
    return Fail(ErrorCode::kDimensionMismatch,
                fmt::format("A has {} columns, expected {} (the size of g)", p.A.cols(), n));
  }
  for (Error e : {CheckSize(p.lower_a.size(), m, "lower_a", "the rows of A"),
                  CheckSize(p.upper_a.size(), m, "upper_a", "the rows of A")}) {
    if (!e.ok()) return e;
  }
  if (p.has_variable_bounds()) {
    for (Error e : {CheckSize(p.lower_x.size(), n, "lower_x", "the size of g, or empty"),
                    CheckSize(p.upper_x.size(), n, "upper_x", "the size of g, or empty")}) {
      if (!e.ok()) return e;
    }
  }
  for (Error e : {CheckFinite(p.H, "H"), CheckFinite(p.g, "g"), CheckFinite(p.A, "A")}) {
    if (!e.ok()) return e;
  }
  if (Error e = CheckBounds(p.lower_a, p.upper_a, "lower_a", "upper_a"); !e.ok()) return e;
  if (Error e = CheckBounds(p.lower_x, p.upper_x, "lower_x", "upper_x"); !e.ok()) return e;
  const double scale = 1.0 + p.H.cwiseAbs().maxCoeff();
  for (Eigen::Index j = 0; j < n; ++j) {
    for (Eigen::Index i = j + 1; i < n; ++i) {
      if (std::abs(p.H(i, j) - p.H(j, i)) > options.symmetry_tol * scale) {
        return Fail(ErrorCode::kNotSymmetric,
                    fmt::format("H is not symmetric: H({}, {}) = {} but H({}, {}) = {}", i, j,
                                p.H(i, j), j, i, p.H(j, i)));
      }
    }
  }
  return Error::Ok();
}

namespace {
// Residuals of one two-sided constraint lo <= v <= hi with multiplier y.
void BoundResiduals(double v, double lo, double hi, double y, double* primal, double* comp) {
  *primal = std::max({*primal, lo - v, v - hi});
  if (y > 0.0) {
    *comp = std::max(*comp, std::isfinite(hi) ? y * std::abs(hi - v) : y);
  } else if (y < 0.0) {
    *comp = std::max(*comp, std::isfinite(lo) ? -y * std::abs(v - lo) : -y);
  }
}
}  // namespace

double KktResidual(const QpProblem& p, const QpSolution& s, QpSummary* summary) {
  const Eigen::Index n = p.g.size(), m = p.A.rows();
  Eigen::VectorXd stat = p.H * s.z + p.g;
  double primal = 0.0, comp = 0.0;
  if (m > 0) {
    stat.noalias() += p.A.transpose() * s.y_a;
    const Eigen::VectorXd Az = p.A * s.z;
    for (Eigen::Index i = 0; i < m; ++i) {
      BoundResiduals(Az[i], p.lower_a[i], p.upper_a[i], s.y_a[i], &primal, &comp);
    }
  }
  if (s.y_x.size() == n) stat += s.y_x;
  if (p.has_variable_bounds()) {
    for (Eigen::Index j = 0; j < n; ++j) {
      BoundResiduals(s.z[j], p.lower_x[j], p.upper_x[j], s.y_x[j], &primal, &comp);
    }
  } else if (s.y_x.size() == n) {
    comp = std::max(comp, s.y_x.cwiseAbs().maxCoeff());
  }
  const double dual = stat.cwiseAbs().maxCoeff();
  if (summary) {
    summary->primal_residual = primal;
    summary->dual_residual = dual;
    summary->complementarity = comp;
  }
  return std::max({primal, dual, comp});
}

std::string QpSummary::BriefReport() const {
  return fmt::format(
      "{}: {} after {} iterations, objective {:.10g}, primal {:.2e}, dual {:.2e}, "
      "compl {:.2e}, {} active{}, setup {:.1f} us, solve {:.1f} us",
      backend, ToString(status), iterations, objective, primal_residual, dual_residual,
      complementarity, active_constraints, warm_started ? " (warm)" : "", setup_time_s * 1e6,
      solve_time_s * 1e6);
}

}  // namespace strnav::opt
