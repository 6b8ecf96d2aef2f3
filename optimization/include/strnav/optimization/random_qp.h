// Random convex QPs whose correct outcome is known by construction, for tests and
// for `strnav bench qp --random` (B4). Every problem takes its randomness from the
// generator passed in, so a seed reproduces the set.
//
// Kinds:
// - kFeasible: generic random rows and bounds placed around a random point, which is
//   therefore feasible; H = M M'/n + 0.1 I. The optimum is unknown: check KKT.
// - kKnownSolution: built backwards from the KKT conditions: a random x*, a random
//   active set with strictly positive multipliers, slack elsewhere, g chosen so that
//   x* is optimal (unique, H being positive definite).
// - kDegenerate: like kKnownSolution but with zero multipliers on some active rows,
//   duplicated active rows and positive combinations of active rows, all tight at x*
//   (linearly dependent, weakly active constraints).
// - kInfeasible: kFeasible plus a row that a positive combination of existing upper
//   bounds contradicts by a margin (or a contradictory pair of equalities): no point
//   satisfies the constraints, which any correct solver must report.
#pragma once

#include <random>

#include "strnav/optimization/qp_problem.h"

namespace strnav::opt {

enum class RandomQpKind { kFeasible, kKnownSolution, kDegenerate, kInfeasible };
const char* ToString(RandomQpKind kind);

struct RandomQp {
  QpProblem problem;
  RandomQpKind kind;
  SolveStatus expected_status;     ///< kSolved, or kInfeasible for kInfeasible
  Eigen::VectorXd known_solution;  ///< x* for kKnownSolution and kDegenerate, else empty
};

/// A random QP with `num_variables` variables and between n/2 and 2n rows (plus
/// variable bounds). Entries are O(1) so absolute residuals are meaningful.
RandomQp GenerateRandomQp(int num_variables, RandomQpKind kind, std::mt19937_64& rng);

}  // namespace strnav::opt
