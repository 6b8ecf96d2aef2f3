#include "strnav/optimization/fault_injection_qp.h"

#include <utility>

namespace strnav::opt {

FaultInjectionQpSolver::FaultInjectionQpSolver(const bool* failing, std::string name)
    : failing_(failing), name_(std::move(name)) {}

Error FaultInjectionQpSolver::Solve(const QpProblem& problem, const QpOptions& options,
                                    QpSolution* solution) {
  if (failing_ != nullptr && *failing_) {
    solution->summary = {};
    solution->summary.backend = name_;
    solution->summary.status = SolveStatus::kNumericalError;
    return Error::Ok();
  }
  return inner_.Solve(problem, options, solution);
}

}  // namespace strnav::opt
