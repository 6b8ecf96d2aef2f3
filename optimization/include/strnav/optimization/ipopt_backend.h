// Ipopt (COIN-OR, Debian's coinor-libipopt-dev 3.11 with MUMPS) behind the strnav
// problem interface: IpoptNlpSolver for NlpProblem through Ipopt's TNLP interface,
// and IpoptQpSolver for QpProblem (the QP handed to the same adapter, with Ipopt told
// that the Jacobian and Hessian are constant).
//
// Options: NlpOptions/QpOptions fields map to Ipopt's max_iter, tol,
// constr_viol_tol and a wall-clock time limit (checked in Ipopt's intermediate
// callback); BackendOption entries are handed to Ipopt's OptionsList as they are
// (an unknown name or a bad value is an ErrorCode::kInvalidOption error naming it).
// Ipopt's banner and output are off unless `print_level` is passed.
//
// Cost: an Ipopt application is created once per solver object; each solve builds
// the sparsity structure and runs the interior-point method (no active-set warm start:
// `warm_start` only reuses the previous primal-dual point). Not thread-safe: MUMPS
// (sequential build) keeps global state, so run Ipopt solves from one thread.
#pragma once

#include <memory>

#include "strnav/optimization/nlp_problem.h"
#include "strnav/optimization/qp_problem.h"

namespace strnav::opt {

class IpoptNlpSolver final : public NlpSolver {
 public:
  IpoptNlpSolver();
  ~IpoptNlpSolver() override;
  std::string Name() const override { return "ipopt"; }
  Error Solve(const NlpProblem& problem, const NlpOptions& options, NlpSolution* solution) override;
  void Reset() override;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

class IpoptQpSolver final : public QpSolver {
 public:
  IpoptQpSolver();
  ~IpoptQpSolver() override;
  std::string Name() const override { return "ipopt"; }
  Error Solve(const QpProblem& problem, const QpOptions& options, QpSolution* solution) override;
  void Reset() override;

 private:
  IpoptNlpSolver nlp_;
  Eigen::VectorXd last_z_;
};

}  // namespace strnav::opt
