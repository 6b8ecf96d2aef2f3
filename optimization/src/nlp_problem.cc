#include "strnav/optimization/nlp_problem.h"

#include <cmath>

#include <fmt/format.h>

#include "validation.h"

namespace strnav::opt {

Error Validate(const NlpOptions& o) {
  auto fail = [](std::string m) { return Error{ErrorCode::kInvalidOption, std::move(m)}; };
  if (o.max_iterations < 1)
    return fail(fmt::format("max_iterations = {} must be >= 1", o.max_iterations));
  if (!(o.time_limit_s > 0.0))
    return fail(fmt::format("time_limit_s = {} must be > 0", o.time_limit_s));
  if (!(o.tolerance > 0.0 && o.tolerance < 1.0)) {
    return fail(fmt::format("tolerance = {} must be in (0, 1)", o.tolerance));
  }
  if (!(o.constraint_tolerance > 0.0 && o.constraint_tolerance < 1.0)) {
    return fail(fmt::format("constraint_tolerance = {} must be in (0, 1)", o.constraint_tolerance));
  }
  for (const BackendOption& b : o.backend_options) {
    if (b.name.empty()) return fail("backend_options: empty name");
  }
  return Error::Ok();
}

Error Validate(const NlpProblem& p) {
  const Eigen::Index n = p.x0.size(), m = p.c_lower.size();
  if (n == 0) return {ErrorCode::kDimensionMismatch, "x0 is empty: the NLP has no variables"};
  for (Error e : {CheckSize(p.x_lower.size(), n, "x_lower", "the size of x0"),
                  CheckSize(p.x_upper.size(), n, "x_upper", "the size of x0"),
                  CheckSize(p.c_upper.size(), m, "c_upper", "the size of c_lower")}) {
    if (!e.ok()) return e;
  }
  for (Eigen::Index i = 0; i < n; ++i) {
    if (!std::isfinite(p.x0[i])) {
      return {ErrorCode::kNonFinite, fmt::format("x0[{}] = {} is not finite", i, p.x0[i])};
    }
  }
  if (Error e = CheckBounds(p.x_lower, p.x_upper, "x_lower", "x_upper"); !e.ok()) return e;
  if (Error e = CheckBounds(p.c_lower, p.c_upper, "c_lower", "c_upper"); !e.ok()) return e;
  if (!p.objective) return {ErrorCode::kMissingFunction, "objective is not set"};
  if (!p.gradient) return {ErrorCode::kMissingFunction, "gradient is not set"};
  if (m > 0 && !p.constraints) {
    return {ErrorCode::kMissingFunction, fmt::format("constraints is not set but m = {}", m)};
  }
  if (m > 0 && !p.jacobian) {
    return {ErrorCode::kMissingFunction, fmt::format("jacobian is not set but m = {}", m)};
  }
  if (p.jacobian_rows.size() != p.jacobian_cols.size()) {
    return {ErrorCode::kInvalidStructure,
            fmt::format("jacobian_rows has {} entries but jacobian_cols {}", p.jacobian_rows.size(),
                        p.jacobian_cols.size())};
  }
  for (size_t k = 0; k < p.jacobian_rows.size(); ++k) {
    if (p.jacobian_rows[k] < 0 || p.jacobian_rows[k] >= m || p.jacobian_cols[k] < 0 ||
        p.jacobian_cols[k] >= n) {
      return {ErrorCode::kInvalidStructure,
              fmt::format("jacobian entry {} = ({}, {}) is outside {}x{}", k, p.jacobian_rows[k],
                          p.jacobian_cols[k], m, n)};
    }
  }
  if (p.hessian_rows.size() != p.hessian_cols.size()) {
    return {ErrorCode::kInvalidStructure,
            fmt::format("hessian_rows has {} entries but hessian_cols {}", p.hessian_rows.size(),
                        p.hessian_cols.size())};
  }
  for (size_t k = 0; k < p.hessian_rows.size(); ++k) {
    const int r = p.hessian_rows[k], c = p.hessian_cols[k];
    if (r < 0 || r >= n || c < 0 || c >= n) {
      return {ErrorCode::kInvalidStructure,
              fmt::format("hessian entry {} = ({}, {}) is outside {}x{}", k, r, c, n, n)};
    }
    if (r < c) {
      return {ErrorCode::kInvalidStructure,
              fmt::format("hessian entry {} = ({}, {}) is above the diagonal (give the lower "
                          "triangle)",
                          k, r, c)};
    }
  }
  if (!p.hessian_rows.empty() && !p.hessian) {
    return {ErrorCode::kMissingFunction, "hessian_rows is set but hessian is not"};
  }
  return Error::Ok();
}

double ConstraintViolation(const NlpProblem& p, const Eigen::VectorXd& x) {
  double v = 0.0;
  for (Eigen::Index i = 0; i < x.size(); ++i) {
    v = std::max({v, p.x_lower[i] - x[i], x[i] - p.x_upper[i]});
  }
  const Eigen::Index m = p.num_constraints();
  if (m == 0) return v;
  Eigen::VectorXd c(m);
  if (!p.constraints(x, c) || !c.allFinite()) return std::numeric_limits<double>::infinity();
  for (Eigen::Index i = 0; i < m; ++i) {
    v = std::max({v, p.c_lower[i] - c[i], c[i] - p.c_upper[i]});
  }
  return v;
}

std::string NlpSummary::BriefReport() const {
  return fmt::format(
      "{}: {} after {} iterations ({} evaluations), objective {:.10g}, violation {:.2e}, "
      "dual {:.2e}, setup {:.1f} us, solve {:.1f} us{}{}",
      backend, ToString(status), iterations, function_evaluations, objective, constraint_violation,
      dual_residual, setup_time_s * 1e6, solve_time_s * 1e6, backend_message.empty() ? "" : " - ",
      backend_message);
}

}  // namespace strnav::opt
