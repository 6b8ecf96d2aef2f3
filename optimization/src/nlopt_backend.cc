#include "strnav/optimization/nlopt_backend.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <nlopt.h>

namespace strnav::opt {
namespace {

using Clock = std::chrono::steady_clock;

struct AlgorithmInfo {
  nlopt_algorithm algorithm;
  bool inequality, equality, needs_gradient, global;
};

const std::map<std::string, AlgorithmInfo>& Algorithms() {
  static const std::map<std::string, AlgorithmInfo> table = {
      {"slsqp", {NLOPT_LD_SLSQP, true, true, true, false}},
      {"mma", {NLOPT_LD_MMA, true, false, true, false}},
      {"lbfgs", {NLOPT_LD_LBFGS, false, false, true, false}},
      {"cobyla", {NLOPT_LN_COBYLA, true, true, false, false}},
      {"bobyqa", {NLOPT_LN_BOBYQA, false, false, false, false}},
      {"neldermead", {NLOPT_LN_NELDERMEAD, false, false, false, false}},
      {"sbplx", {NLOPT_LN_SBPLX, false, false, false, false}},
      {"crs2", {NLOPT_GN_CRS2_LM, false, false, false, true}},
      {"direct", {NLOPT_GN_DIRECT_L, false, false, false, true}},
      {"isres", {NLOPT_GN_ISRES, true, true, false, true}},
  };
  return table;
}

// What the C callbacks need. NLopt's vector constraints take dense gradients (one row of
// n per constraint); the problem's Jacobian is sparse triplets. The triplets are grouped
// by constraint row once (CSR: row_start, entries), and each NLopt row is zeroed and
// scattered from its own entries: no m x n intermediate. The inequality and equality
// callbacks of one iterate share one evaluation of c and of the Jacobian (x cached).
struct Context {
  const NlpProblem* problem;
  nlopt_opt opt;
  std::vector<int> ineq_rows, eq_rows;  // constraint indices per NLopt constraint block
  std::vector<int> ineq_sign;           // +1: c - c_upper <= 0, -1: c_lower - c <= 0
  std::vector<int> row_start;           // entries of constraint i: row_start[i] .. [i + 1]
  std::vector<int> entries;             // triplet indices, grouped by row
  Eigen::VectorXd c, jac_values;
  Eigen::VectorXd cached_x;  // the x of c (and of jac_values when jac_cached)
  bool c_cached = false, jac_cached = false;
  int evaluations = 0;
  bool failed = false;

  void GroupJacobianByRow() {
    const int m = problem->num_constraints();
    row_start.assign(static_cast<size_t>(m) + 1, 0);
    for (int r : problem->jacobian_rows) ++row_start[static_cast<size_t>(r) + 1];
    for (int i = 0; i < m; ++i) row_start[i + 1] += row_start[i];
    entries.resize(problem->jacobian_rows.size());
    std::vector<int> next(row_start.begin(), row_start.end() - 1);
    for (size_t k = 0; k < problem->jacobian_rows.size(); ++k) {
      entries[next[problem->jacobian_rows[k]]++] = static_cast<int>(k);
    }
  }
  bool EvalConstraints(const double* x, bool with_jacobian) {
    const int n = problem->num_variables();
    Eigen::Map<const Eigen::VectorXd> xm(x, n);
    if (!c_cached || cached_x != xm) {
      c_cached = jac_cached = false;
      cached_x = xm;
      if (!problem->constraints(xm, c) || !c.allFinite()) return false;
      c_cached = true;
    }
    if (with_jacobian && !jac_cached) {
      if (!problem->jacobian(xm, jac_values)) return false;
      jac_cached = true;
    }
    return true;
  }
  // Row k of an NLopt gradient (n values) = sign * d c_i / dx.
  void ScatterRow(int i, double sign, unsigned n, double* row) const {
    std::fill(row, row + n, 0.0);
    for (int e = row_start[i]; e < row_start[i + 1]; ++e) {
      const int k = entries[e];
      row[problem->jacobian_cols[k]] += sign * jac_values[k];
    }
  }
  void Fail() {
    failed = true;
    nlopt_force_stop(opt);
  }
};

double Objective(unsigned n, const double* x, double* grad, void* data) {
  auto* ctx = static_cast<Context*>(data);
  ++ctx->evaluations;
  Eigen::Map<const Eigen::VectorXd> xm(x, n);
  double f = 0.0;
  if (!ctx->problem->objective(xm, &f) || !std::isfinite(f)) {
    ctx->Fail();
    return HUGE_VAL;
  }
  if (grad != nullptr) {
    Eigen::Map<Eigen::VectorXd> gm(grad, n);
    if (!ctx->problem->gradient(xm, gm)) ctx->Fail();
  }
  return f;
}

void Inequalities(unsigned m, double* result, unsigned n, const double* x, double* grad,
                  void* data) {
  auto* ctx = static_cast<Context*>(data);
  if (!ctx->EvalConstraints(x, grad != nullptr)) {
    ctx->Fail();
    return;
  }
  for (unsigned k = 0; k < m; ++k) {
    const int i = ctx->ineq_rows[k];
    const double s = ctx->ineq_sign[k];
    result[k] = s > 0 ? ctx->c[i] - ctx->problem->c_upper[i] : ctx->problem->c_lower[i] - ctx->c[i];
    if (grad != nullptr) ctx->ScatterRow(i, s, n, grad + static_cast<size_t>(k) * n);
  }
}

void Equalities(unsigned m, double* result, unsigned n, const double* x, double* grad, void* data) {
  auto* ctx = static_cast<Context*>(data);
  if (!ctx->EvalConstraints(x, grad != nullptr)) {
    ctx->Fail();
    return;
  }
  for (unsigned k = 0; k < m; ++k) {
    const int i = ctx->eq_rows[k];
    result[k] = ctx->c[i] - ctx->problem->c_lower[i];
    if (grad != nullptr) ctx->ScatterRow(i, 1.0, n, grad + static_cast<size_t>(k) * n);
  }
}

Error Invalid(std::string message) { return {ErrorCode::kInvalidOption, std::move(message)}; }

// NLopt's algorithm of that short name ("LN_SBPLX"), compared as
// nlopt_algorithm_from_string does; that function returns -1 for an unknown name, which
// is no value of the enum (undefined behaviour to load), so it is not called.
std::optional<nlopt_algorithm> AlgorithmNamed(const std::string& name) {
  for (int k = 0; k < NLOPT_NUM_ALGORITHMS; ++k) {
    const auto a = static_cast<nlopt_algorithm>(k);
    if (name == nlopt_algorithm_to_string(a)) return a;
  }
  return std::nullopt;
}

}  // namespace

std::vector<std::string> NloptSolver::AlgorithmNames() {
  std::vector<std::string> names;
  for (const auto& [name, info] : Algorithms()) names.push_back(name);
  return names;
}

bool NloptSolver::IsAlgorithm(const std::string& name) {
  return Algorithms().count(name) > 0 || AlgorithmNamed(name).has_value();
}

Error NloptSolver::Solve(const NlpProblem& problem, const NlpOptions& options,
                         NlpSolution* solution) {
  const auto t0 = Clock::now();
  if (Error e = Validate(options); !e.ok()) return e;
  if (Error e = Validate(problem); !e.ok()) return e;

  AlgorithmInfo info{};
  if (auto it = Algorithms().find(options.algorithm); it != Algorithms().end()) {
    info = it->second;
  } else {
    const std::optional<nlopt_algorithm> a = AlgorithmNamed(options.algorithm);
    if (!a) {
      return Invalid(fmt::format("algorithm = '{}' is not an NLopt algorithm (use one of {})",
                                 options.algorithm, fmt::join(AlgorithmNames(), ", ")));
    }
    const std::string name = options.algorithm;
    const bool gradient = name.size() > 1 && name[1] == 'D';
    const bool global = name[0] == 'G';
    const bool constrained = name.find("COBYLA") != std::string::npos ||
                             name.find("SLSQP") != std::string::npos ||
                             name.find("ISRES") != std::string::npos;
    info = {*a, constrained || name.find("MMA") != std::string::npos, constrained, gradient,
            global};
  }

  const int n = problem.num_variables(), m = problem.num_constraints();
  Context ctx;
  ctx.problem = &problem;
  ctx.c.resize(m);
  ctx.jac_values.resize(static_cast<Eigen::Index>(problem.jacobian_rows.size()));
  ctx.GroupJacobianByRow();
  for (int i = 0; i < m; ++i) {
    if (problem.c_lower[i] == problem.c_upper[i]) {
      ctx.eq_rows.push_back(i);
      continue;
    }
    if (std::isfinite(problem.c_upper[i])) {
      ctx.ineq_rows.push_back(i);
      ctx.ineq_sign.push_back(+1);
    }
    if (std::isfinite(problem.c_lower[i])) {
      ctx.ineq_rows.push_back(i);
      ctx.ineq_sign.push_back(-1);
    }
  }
  if (!ctx.ineq_rows.empty() && !info.inequality) {
    return Invalid(fmt::format("algorithm = '{}' takes no inequality constraints ({} given)",
                               options.algorithm, ctx.ineq_rows.size()));
  }
  if (!ctx.eq_rows.empty() && !info.equality) {
    return Invalid(fmt::format("algorithm = '{}' takes no equality constraints ({} given)",
                               options.algorithm, ctx.eq_rows.size()));
  }
  if (info.global && !(problem.x_lower.allFinite() && problem.x_upper.allFinite())) {
    return Invalid(fmt::format("algorithm = '{}' is global and needs finite variable bounds",
                               options.algorithm));
  }

  nlopt_opt opt = nlopt_create(info.algorithm, static_cast<unsigned>(n));
  if (opt == nullptr) return {ErrorCode::kBackendFailure, "nlopt_create failed"};
  ctx.opt = opt;
  struct Destroy {
    nlopt_opt o;
    ~Destroy() { nlopt_destroy(o); }
  } destroy{opt};

  nlopt_set_lower_bounds(opt, problem.x_lower.data());
  nlopt_set_upper_bounds(opt, problem.x_upper.data());
  nlopt_set_min_objective(opt, Objective, &ctx);
  if (!ctx.ineq_rows.empty()) {
    std::vector<double> tol(ctx.ineq_rows.size(), options.constraint_tolerance);
    nlopt_add_inequality_mconstraint(opt, static_cast<unsigned>(tol.size()), Inequalities, &ctx,
                                     tol.data());
  }
  if (!ctx.eq_rows.empty()) {
    std::vector<double> tol(ctx.eq_rows.size(), options.constraint_tolerance);
    nlopt_add_equality_mconstraint(opt, static_cast<unsigned>(tol.size()), Equalities, &ctx,
                                   tol.data());
  }
  nlopt_set_ftol_rel(opt, options.tolerance);
  nlopt_set_xtol_rel(opt, options.tolerance);
  nlopt_set_maxeval(opt, options.max_iterations);
  if (std::isfinite(options.time_limit_s)) nlopt_set_maxtime(opt, options.time_limit_s);
  for (const BackendOption& b : options.backend_options) {
    double v = 0.0;
    if (const double* d = std::get_if<double>(&b.value)) {
      v = *d;
    } else if (const int* i = std::get_if<int>(&b.value)) {
      v = *i;
    } else {
      return Invalid(fmt::format("backend_options: {} needs a number", b.name));
    }
    if (b.name == "ftol_abs") {
      nlopt_set_ftol_abs(opt, v);
    } else if (b.name == "xtol_abs") {
      nlopt_set_xtol_abs1(opt, v);
    } else if (b.name == "initial_step") {
      nlopt_set_initial_step1(opt, v);
    } else if (b.name == "population") {
      nlopt_set_population(opt, static_cast<unsigned>(v));
    } else if (b.name == "vector_storage") {
      nlopt_set_vector_storage(opt, static_cast<unsigned>(v));
    } else {
      return Invalid(
          fmt::format("backend_options: NLopt has no option '{}' (ftol_abs, "
                      "xtol_abs, initial_step, population)",
                      b.name));
    }
  }
  nlopt_srand(options.seed);

  NlpSolution& s = *solution;
  s.x = problem.x0.cwiseMax(problem.x_lower).cwiseMin(problem.x_upper);
  double f = 0.0;
  const auto t_setup = Clock::now();
  const nlopt_result r = nlopt_optimize(opt, s.x.data(), &f);
  const auto t_end = Clock::now();

  s.lambda.setZero(m);
  s.bound_multipliers.setZero(n);
  s.summary = NlpSummary{};
  s.summary.backend = Name();
  s.summary.iterations = ctx.evaluations;
  s.summary.function_evaluations = ctx.evaluations;
  s.summary.objective = f;
  s.summary.dual_residual = std::nan("");
  s.summary.constraint_violation = ConstraintViolation(problem, s.x);
  s.summary.backend_message =
      fmt::format("NLopt {}: result {}", nlopt_algorithm_name(info.algorithm), static_cast<int>(r));
  s.summary.setup_time_s = std::chrono::duration<double>(t_setup - t0).count();
  s.summary.solve_time_s = std::chrono::duration<double>(t_end - t_setup).count();
  const bool feasible = s.summary.constraint_violation <= 10 * options.constraint_tolerance;
  if (ctx.failed || r == NLOPT_FORCED_STOP) {
    s.summary.status = SolveStatus::kEvaluationError;
  } else if (r == NLOPT_MAXEVAL_REACHED) {
    s.summary.status = SolveStatus::kMaxIterations;
  } else if (r == NLOPT_MAXTIME_REACHED) {
    s.summary.status = SolveStatus::kTimeLimit;
  } else if (r == NLOPT_INVALID_ARGS) {
    return Invalid(
        fmt::format("NLopt rejected the problem or options (algorithm '{}')", options.algorithm));
  } else if (r > 0 || r == NLOPT_ROUNDOFF_LIMITED) {
    s.summary.status = feasible ? SolveStatus::kSolved : SolveStatus::kNumericalError;
  } else {
    s.summary.status = SolveStatus::kNumericalError;
  }
  return Error::Ok();
}

}  // namespace strnav::opt
