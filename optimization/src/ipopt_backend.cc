#include "strnav/optimization/ipopt_backend.h"

#include <chrono>
#include <cmath>

#include <fmt/format.h>
#include <IpIpoptApplication.hpp>
#include <IpTNLP.hpp>

namespace strnav::opt {
namespace {

using Clock = std::chrono::steady_clock;
using Ipopt::Index;
using Ipopt::Number;

constexpr double kIpoptInf = 1e20;  // beyond Ipopt's +-1e19 "no bound" threshold

double Clamp(double v) { return std::max(-kIpoptInf, std::min(kIpoptInf, v)); }

// Adapter from NlpProblem to Ipopt's TNLP; owns nothing but the copies of the
// results.
class Adapter : public Ipopt::TNLP {
 public:
  Adapter(const NlpProblem& p, const NlpOptions& o, const NlpSolution* warm,
          Clock::time_point start)
      : p_(p), o_(o), warm_(warm), start_(start) {}

  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac, Index& nnz_h,
                    IndexStyleEnum& style) override {
    n = p_.num_variables();
    m = p_.num_constraints();
    nnz_jac = static_cast<Index>(p_.jacobian_rows.size());
    nnz_h = static_cast<Index>(p_.hessian_rows.size());
    style = C_STYLE;
    return true;
  }
  bool get_bounds_info(Index n, Number* xl, Number* xu, Index m, Number* gl, Number* gu) override {
    for (Index i = 0; i < n; ++i) {
      xl[i] = Clamp(p_.x_lower[i]);
      xu[i] = Clamp(p_.x_upper[i]);
    }
    for (Index i = 0; i < m; ++i) {
      gl[i] = Clamp(p_.c_lower[i]);
      gu[i] = Clamp(p_.c_upper[i]);
    }
    return true;
  }
  bool get_starting_point(Index n, bool init_x, Number* x, bool init_z, Number* zl, Number* zu,
                          Index m, bool init_lambda, Number* lambda) override {
    if (init_x) Eigen::Map<Eigen::VectorXd>(x, n) = p_.x0;
    if (init_z) {  // only asked for with warm_start_init_point
      for (Index i = 0; i < n; ++i) {
        const double y = warm_ ? warm_->bound_multipliers[i] : 0.0;
        zl[i] = std::max(0.0, -y) + 1e-8;
        zu[i] = std::max(0.0, y) + 1e-8;
      }
    }
    if (init_lambda) {
      for (Index i = 0; i < m; ++i) lambda[i] = warm_ ? warm_->lambda[i] : 0.0;
    }
    return true;
  }
  bool eval_f(Index n, const Number* x, bool, Number& f) override {
    ++evaluations_;
    return p_.objective(Eigen::Map<const Eigen::VectorXd>(x, n), &f) && std::isfinite(f);
  }
  bool eval_grad_f(Index n, const Number* x, bool, Number* grad) override {
    Eigen::Map<Eigen::VectorXd> gm(grad, n);
    return p_.gradient(Eigen::Map<const Eigen::VectorXd>(x, n), gm);
  }
  bool eval_g(Index n, const Number* x, bool, Index m, Number* g) override {
    if (m == 0) return true;
    Eigen::Map<Eigen::VectorXd> gm(g, m);
    return p_.constraints(Eigen::Map<const Eigen::VectorXd>(x, n), gm);
  }
  bool eval_jac_g(Index n, const Number* x, bool, Index, Index nele, Index* rows, Index* cols,
                  Number* values) override {
    if (values == nullptr) {
      for (Index k = 0; k < nele; ++k) {
        rows[k] = p_.jacobian_rows[k];
        cols[k] = p_.jacobian_cols[k];
      }
      return true;
    }
    if (nele == 0) return true;
    Eigen::Map<Eigen::VectorXd> v(values, nele);
    return p_.jacobian(Eigen::Map<const Eigen::VectorXd>(x, n), v);
  }
  bool eval_h(Index n, const Number* x, bool, Number sigma, Index m, const Number* lambda, bool,
              Index nele, Index* rows, Index* cols, Number* values) override {
    if (!p_.has_hessian()) return false;
    if (values == nullptr) {
      for (Index k = 0; k < nele; ++k) {
        rows[k] = p_.hessian_rows[k];
        cols[k] = p_.hessian_cols[k];
      }
      return true;
    }
    Eigen::Map<Eigen::VectorXd> v(values, nele);
    return p_.hessian(Eigen::Map<const Eigen::VectorXd>(x, n), sigma,
                      Eigen::Map<const Eigen::VectorXd>(lambda, m), v);
  }
  bool intermediate_callback(Ipopt::AlgorithmMode, Index iter, Number, Number, Number inf_du,
                             Number, Number, Number, Number, Number, Index, const Ipopt::IpoptData*,
                             Ipopt::IpoptCalculatedQuantities*) override {
    iterations_ = iter;
    dual_inf_ = inf_du;
    if (std::isfinite(o_.time_limit_s) &&
        std::chrono::duration<double>(Clock::now() - start_).count() > o_.time_limit_s) {
      timed_out_ = true;
      return false;
    }
    return true;
  }
  void finalize_solution(Ipopt::SolverReturn status, Index n, const Number* x, const Number* zl,
                         const Number* zu, Index m, const Number*, const Number* lambda, Number obj,
                         const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {
    status_ = status;
    x_ = Eigen::Map<const Eigen::VectorXd>(x, n);
    z_ = Eigen::Map<const Eigen::VectorXd>(zu, n) - Eigen::Map<const Eigen::VectorXd>(zl, n);
    lambda_ = Eigen::Map<const Eigen::VectorXd>(lambda, m);
    objective_ = obj;
  }

  const NlpProblem& p_;
  const NlpOptions& o_;
  const NlpSolution* warm_;
  Clock::time_point start_;
  Ipopt::SolverReturn status_ = Ipopt::UNASSIGNED;
  Eigen::VectorXd x_, z_, lambda_;
  double objective_ = 0.0, dual_inf_ = std::nan("");
  int iterations_ = 0, evaluations_ = 0;
  bool timed_out_ = false;
};

SolveStatus MapStatus(Ipopt::SolverReturn s, bool timed_out) {
  switch (s) {
    case Ipopt::SUCCESS:
    case Ipopt::STOP_AT_ACCEPTABLE_POINT:
      return SolveStatus::kSolved;
    case Ipopt::MAXITER_EXCEEDED:
      return SolveStatus::kMaxIterations;
    case Ipopt::CPUTIME_EXCEEDED:
      return SolveStatus::kTimeLimit;
    case Ipopt::USER_REQUESTED_STOP:
      return timed_out ? SolveStatus::kTimeLimit : SolveStatus::kNumericalError;
    case Ipopt::LOCAL_INFEASIBILITY:
      return SolveStatus::kInfeasible;
    case Ipopt::INVALID_NUMBER_DETECTED:
      return SolveStatus::kEvaluationError;
    default:
      return SolveStatus::kNumericalError;
  }
}

const char* ReturnName(Ipopt::SolverReturn s) {
  switch (s) {
    case Ipopt::SUCCESS:
      return "Ipopt: success";
    case Ipopt::MAXITER_EXCEEDED:
      return "Ipopt: maximum iterations exceeded";
    case Ipopt::CPUTIME_EXCEEDED:
      return "Ipopt: CPU time exceeded";
    case Ipopt::STOP_AT_TINY_STEP:
      return "Ipopt: stopped at tiny step";
    case Ipopt::STOP_AT_ACCEPTABLE_POINT:
      return "Ipopt: acceptable point";
    case Ipopt::LOCAL_INFEASIBILITY:
      return "Ipopt: converged to a point of local infeasibility";
    case Ipopt::USER_REQUESTED_STOP:
      return "Ipopt: stopped by the callback (time limit)";
    case Ipopt::DIVERGING_ITERATES:
      return "Ipopt: diverging iterates";
    case Ipopt::RESTORATION_FAILURE:
      return "Ipopt: restoration failed";
    case Ipopt::ERROR_IN_STEP_COMPUTATION:
      return "Ipopt: error in step computation";
    case Ipopt::INVALID_NUMBER_DETECTED:
      return "Ipopt: invalid number in an evaluation";
    case Ipopt::TOO_FEW_DEGREES_OF_FREEDOM:
      return "Ipopt: too few degrees of freedom";
    default:
      return "Ipopt: failed";
  }
}

Error SetOption(Ipopt::OptionsList& list, const BackendOption& o) {
  bool ok = false;
  std::string shown;
  if (const int* i = std::get_if<int>(&o.value)) {
    ok = list.SetIntegerValue(o.name, *i);
    shown = std::to_string(*i);
  } else if (const double* d = std::get_if<double>(&o.value)) {
    ok = list.SetNumericValue(o.name, *d);
    shown = fmt::format("{}", *d);
  } else {
    const std::string& s = std::get<std::string>(o.value);
    ok = list.SetStringValue(o.name, s);
    shown = s;
  }
  if (ok) return Error::Ok();
  return {ErrorCode::kInvalidOption,
          fmt::format("backend_options: Ipopt rejects {} = {} (unknown option or bad value)",
                      o.name, shown)};
}

}  // namespace

struct IpoptNlpSolver::Impl {
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app;
  NlpSolution last;  // for warm starts
  bool has_last = false;
};

IpoptNlpSolver::IpoptNlpSolver() : impl_(std::make_unique<Impl>()) {
  impl_->app = IpoptApplicationFactory();
  impl_->app->RethrowNonIpoptException(false);
}
IpoptNlpSolver::~IpoptNlpSolver() = default;
void IpoptNlpSolver::Reset() { impl_->has_last = false; }

Error IpoptNlpSolver::Solve(const NlpProblem& problem, const NlpOptions& options,
                            NlpSolution* solution) {
  const auto t0 = Clock::now();
  if (Error e = Validate(options); !e.ok()) return e;
  if (Error e = Validate(problem); !e.ok()) return e;

  Ipopt::OptionsList& list = *impl_->app->Options();
  list.clear();
  list.SetIntegerValue("print_level", 0);
  list.SetStringValue("sb", "yes");
  list.SetIntegerValue("max_iter", options.max_iterations);
  list.SetNumericValue("tol", options.tolerance);
  list.SetNumericValue("constr_viol_tol", options.constraint_tolerance);
  list.SetStringValue("hessian_approximation", problem.has_hessian() ? "exact" : "limited-memory");
  const int n = problem.num_variables(), m = problem.num_constraints();
  const bool given = problem.lambda0.size() == m && problem.bound_multipliers0.size() == n &&
                     problem.lambda0.allFinite() && problem.bound_multipliers0.allFinite();
  const bool warm =
      options.warm_start &&
      (given || (impl_->has_last && impl_->last.x.size() == n && impl_->last.lambda.size() == m));
  NlpSolution duals;  // the warm start's multipliers
  if (warm) {
    if (given) {
      duals.lambda = problem.lambda0;
      duals.bound_multipliers = problem.bound_multipliers0;
    } else {
      duals = impl_->last;
    }
    list.SetStringValue("warm_start_init_point", "yes");
    list.SetNumericValue("mu_init", 1e-6);
    list.SetNumericValue("warm_start_bound_push", 1e-9);
    list.SetNumericValue("warm_start_bound_frac", 1e-9);
    list.SetNumericValue("warm_start_slack_bound_push", 1e-9);
    list.SetNumericValue("warm_start_slack_bound_frac", 1e-9);
    list.SetNumericValue("warm_start_mult_bound_push", 1e-9);
  }
  for (const BackendOption& o : options.backend_options) {
    if (Error e = SetOption(list, o); !e.ok()) return e;
  }
  if (impl_->app->Initialize("") != Ipopt::Solve_Succeeded) {
    return {ErrorCode::kBackendFailure, "Ipopt failed to initialize"};
  }

  Ipopt::SmartPtr<Adapter> adapter = new Adapter(problem, options, warm ? &duals : nullptr, t0);
  const auto t_setup = Clock::now();
  const Ipopt::ApplicationReturnStatus ret = impl_->app->OptimizeTNLP(adapter);
  const auto t_end = Clock::now();
  if (ret == Ipopt::Invalid_Option) {
    return {ErrorCode::kInvalidOption, "Ipopt rejected an option (see backend_options)"};
  }

  NlpSolution& s = *solution;
  s.summary = NlpSummary{};
  s.summary.backend = Name();
  if (adapter->status_ == Ipopt::UNASSIGNED) {  // Ipopt stopped before finalize_solution
    s.x = problem.x0;
    s.lambda.setZero(problem.num_constraints());
    s.bound_multipliers.setZero(problem.num_variables());
    s.summary.status = ret == Ipopt::Not_Enough_Degrees_Of_Freedom ? SolveStatus::kInfeasible
                                                                   : SolveStatus::kNumericalError;
    s.summary.backend_message = fmt::format("Ipopt returned {}", static_cast<int>(ret));
  } else {
    s.x = adapter->x_;
    s.lambda = adapter->lambda_;
    s.bound_multipliers = adapter->z_;
    s.summary.status = MapStatus(adapter->status_, adapter->timed_out_);
    s.summary.objective = adapter->objective_;
    s.summary.backend_message = ReturnName(adapter->status_);
  }
  s.summary.iterations = adapter->iterations_;
  s.summary.function_evaluations = adapter->evaluations_;
  s.summary.dual_residual = adapter->dual_inf_;
  s.summary.constraint_violation = ConstraintViolation(problem, s.x);
  s.summary.setup_time_s = std::chrono::duration<double>(t_setup - t0).count();
  s.summary.solve_time_s = std::chrono::duration<double>(t_end - t_setup).count();
  impl_->last = s;
  impl_->has_last = s.summary.status == SolveStatus::kSolved;
  return Error::Ok();
}

}  // namespace strnav::opt

namespace strnav::opt {

IpoptQpSolver::IpoptQpSolver() = default;
IpoptQpSolver::~IpoptQpSolver() = default;
void IpoptQpSolver::Reset() {
  nlp_.Reset();
  last_z_.resize(0);
}

Error IpoptQpSolver::Solve(const QpProblem& qp, const QpOptions& options, QpSolution* solution) {
  const auto t0 = Clock::now();
  if (Error e = Validate(qp, options); !e.ok()) return e;
  const int n = qp.num_variables();
  const double inf = std::numeric_limits<double>::infinity();

  // Rows with two infinite bounds say nothing; Ipopt gets the others.
  std::vector<int> rows;
  for (int i = 0; i < qp.num_rows(); ++i) {
    if (std::isfinite(qp.lower_a[i]) || std::isfinite(qp.upper_a[i])) rows.push_back(i);
  }
  const int m = static_cast<int>(rows.size());

  NlpProblem nlp;
  nlp.x0 = (options.warm_start && last_z_.size() == n) ? last_z_ : Eigen::VectorXd::Zero(n);
  nlp.x_lower = qp.has_variable_bounds() ? qp.lower_x : Eigen::VectorXd::Constant(n, -inf);
  nlp.x_upper = qp.has_variable_bounds() ? qp.upper_x : Eigen::VectorXd::Constant(n, inf);
  nlp.x0 = nlp.x0.cwiseMax(nlp.x_lower).cwiseMin(nlp.x_upper);
  nlp.c_lower.resize(m);
  nlp.c_upper.resize(m);
  Eigen::MatrixXd A(m, n);
  for (int k = 0; k < m; ++k) {
    A.row(k) = qp.A.row(rows[k]);
    nlp.c_lower[k] = qp.lower_a[rows[k]];
    nlp.c_upper[k] = qp.upper_a[rows[k]];
  }
  std::vector<double> jac_values, hess_values;
  for (int k = 0; k < m; ++k) {
    for (int j = 0; j < n; ++j) {
      if (A(k, j) != 0.0) {
        nlp.jacobian_rows.push_back(k);
        nlp.jacobian_cols.push_back(j);
        jac_values.push_back(A(k, j));
      }
    }
  }
  for (int j = 0; j < n; ++j) {
    for (int i = j; i < n; ++i) {
      if (qp.H(i, j) != 0.0) {
        nlp.hessian_rows.push_back(i);
        nlp.hessian_cols.push_back(j);
        hess_values.push_back(qp.H(i, j));
      }
    }
  }
  nlp.objective = [&qp](const ConstVectorRef& x, double* f) {
    *f = 0.5 * x.dot(qp.H * x) + qp.g.dot(x);
    return true;
  };
  nlp.gradient = [&qp](const ConstVectorRef& x, VectorRef grad) {
    grad.noalias() = qp.H * x + qp.g;
    return true;
  };
  nlp.constraints = [&A](const ConstVectorRef& x, VectorRef c) {
    c.noalias() = A * x;
    return true;
  };
  nlp.jacobian = [&jac_values](const ConstVectorRef&, VectorRef v) {
    v = Eigen::Map<const Eigen::VectorXd>(jac_values.data(), v.size());
    return true;
  };
  nlp.hessian = [&hess_values](const ConstVectorRef&, double sigma, const ConstVectorRef&,
                               VectorRef v) {
    v = sigma * Eigen::Map<const Eigen::VectorXd>(hess_values.data(), v.size());
    return true;
  };
  if (nlp.hessian_rows.empty()) {  // H = 0: an LP; Ipopt still wants a structure
    nlp.hessian_rows.push_back(0);
    nlp.hessian_cols.push_back(0);
    hess_values.push_back(0.0);
  }

  NlpOptions nopt;
  nopt.max_iterations = options.max_iterations;
  nopt.time_limit_s = options.time_limit_s;
  nopt.tolerance = 1e-10;
  nopt.constraint_tolerance = options.feasibility_tol;
  nopt.backend_options = {{"hessian_constant", std::string("yes")},
                          {"jac_c_constant", std::string("yes")},
                          {"jac_d_constant", std::string("yes")},
                          {"mu_strategy", std::string("adaptive")},
                          {"bound_relax_factor", 0.0},
                          // Weakly active constraints (zero multiplier) converge like
                          // sqrt(mu): drive complementarity far down so that the primal
                          // solution is accurate to ~1e-7 on degenerate QPs too.
                          {"compl_inf_tol", 1e-14}};
  for (const BackendOption& o : options.backend_options) nopt.backend_options.push_back(o);

  NlpSolution ns;
  const auto t_setup = Clock::now();
  if (Error e = nlp_.Solve(nlp, nopt, &ns); !e.ok()) return e;

  QpSolution& s = *solution;
  s.z = ns.x;
  s.y_a.setZero(qp.num_rows());
  for (int k = 0; k < m; ++k) s.y_a[rows[k]] = ns.lambda[k];
  s.y_x = qp.has_variable_bounds() ? ns.bound_multipliers : Eigen::VectorXd::Zero(n);
  s.summary = QpSummary{};
  s.summary.backend = Name();
  s.summary.status = ns.summary.status;
  s.summary.iterations = ns.summary.iterations;
  s.summary.objective = qp.Objective(s.z);
  s.summary.warm_started = options.warm_start && last_z_.size() == n;
  KktResidual(qp, s, &s.summary);
  // Interior-point multipliers are never exactly zero: count the clearly active ones.
  const double active_tol = 1e-6 * (1.0 + (s.y_a.size() ? s.y_a.cwiseAbs().maxCoeff() : 0.0) +
                                    s.y_x.cwiseAbs().maxCoeff());
  s.summary.active_constraints = static_cast<int>((s.y_a.array().abs() > active_tol).count() +
                                                  (s.y_x.array().abs() > active_tol).count());
  s.summary.setup_time_s =
      std::chrono::duration<double>(t_setup - t0).count() + ns.summary.setup_time_s;
  s.summary.solve_time_s = ns.summary.solve_time_s;
  if (s.summary.status == SolveStatus::kSolved) last_z_ = s.z;
  return Error::Ok();
}

}  // namespace strnav::opt
