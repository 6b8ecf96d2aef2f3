// A dense active-set solver for strictly convex QPs (QpProblem).
//
// Written here because no Debian package offers a dense active-set QP solver with
// warm starts. It implements the dual method of
//   D. Goldfarb and A. Idnani, "A numerically stable dual method for solving
//   strictly convex quadratic programs", Math. Programming 27 (1983) 1-33,
// from the paper's formulas: it starts at the unconstrained minimum, repeatedly adds
// the most violated constraint, and drops active constraints whose multiplier would
// turn negative, keeping the factorization J = L^-T Q (G = L L') and the triangular
// R of the active normals up to date with Givens rotations. Each iteration is
// O(n^2 + n m); a solve is typically a few tens of iterations.
//
// Properties:
// - H must be positive definite (status kNonConvex otherwise; Ipopt accepts PSD H).
// - Infeasibility is proven, not guessed: when the most violated constraint lies in
//   the span of the active normals and no active multiplier can be decreased, the
//   duals grow without bound (Goldfarb-Idnani step 2(c)), which certifies that no
//   point satisfies all constraints. Status kInfeasible.
// - Warm start: with QpOptions::warm_start, the solver first re-activates the active
//   set of its previous solve (when the dimensions match), solves the
//   equality-constrained problem on it, drops constraints with negative multipliers,
//   and continues the dual method from there. Typical for MPC, where consecutive
//   problems differ little: often zero or one iteration.
// - Rows and bounds are scaled to unit norm internally; the returned multipliers are
//   those of the problem as given.
// Memory: O(n^2 + n m), allocated on the first solve of a size and then reused.
#pragma once

#include <memory>
#include <vector>

#include "strnav/optimization/qp_problem.h"

namespace strnav::opt {

class ActiveSetQpSolver final : public QpSolver {
 public:
  ActiveSetQpSolver();
  ~ActiveSetQpSolver() override;
  std::string Name() const override { return "active_set"; }
  Error Solve(const QpProblem& problem, const QpOptions& options, QpSolution* solution) override;
  void Reset() override;

 private:
  struct Workspace;
  std::unique_ptr<Workspace> ws_;
};

}  // namespace strnav::opt
