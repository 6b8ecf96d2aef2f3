// A QP backend that fails on demand, for fault injection: `strnav demo --fault
// solver_failure@T:D` and the controllers' fallback tests. It solves with the active-set
// backend, except while the switch it watches is on: then it returns Error::Ok() with
// SolveStatus::kNumericalError and no solution, as a backend that broke down would.
//
//   bool failing = false;
//   opt::RegisterQpSolver("flaky", [&] {
//     return std::make_unique<opt::FaultInjectionQpSolver>(&failing);
//   });
//
// The switch is read at every Solve and is not synchronised: set it from the thread
// that runs the controller.
#pragma once

#include <string>

#include "strnav/optimization/active_set_qp.h"
#include "strnav/optimization/qp_problem.h"

namespace strnav::opt {

class FaultInjectionQpSolver final : public QpSolver {
 public:
  /// `failing` must outlive the solver; `name` is what Name() and the summaries report.
  explicit FaultInjectionQpSolver(const bool* failing, std::string name = "fault_injection");
  std::string Name() const override { return name_; }
  Error Solve(const QpProblem& problem, const QpOptions& options, QpSolution* solution) override;
  void Reset() override { inner_.Reset(); }

 private:
  const bool* failing_;
  std::string name_;
  ActiveSetQpSolver inner_;
};

}  // namespace strnav::opt
