// The QP backends on hand-solved problems, infeasible problems and random problems
// with known outcomes; active set and Ipopt must agree.
#include <random>

#include <gtest/gtest.h>

#include "qp_test_util.h"
#include "strnav/optimization/active_set_qp.h"
#include "strnav/optimization/ipopt_backend.h"
#include "strnav/optimization/random_qp.h"

namespace strnav::opt {
namespace {

using testing::AddRow;
using testing::Diagonal;
using testing::kInf;

class QpBackends : public ::testing::TestWithParam<std::string> {
 protected:
  std::unique_ptr<QpSolver> Make() {
    if (GetParam() == "active_set") return std::make_unique<ActiveSetQpSolver>();
    return std::make_unique<IpoptQpSolver>();
  }
  // Tolerance of the solution: the active set is exact, Ipopt to its tolerance.
  double Tol() const { return GetParam() == "active_set" ? 1e-10 : 1e-6; }

  QpSolution SolveOk(const QpProblem& p, QpOptions o = {}) {
    QpSolution s;
    auto solver = Make();
    const Error e = solver->Solve(p, o, &s);
    EXPECT_TRUE(e.ok()) << e.message;
    return s;
  }
};

TEST_P(QpBackends, Unconstrained) {
  // min 0.5 (2 z0^2 + 4 z1^2) + (-2 z0 + 8 z1)  ->  z = (1, -2)
  const QpProblem p = Diagonal(Eigen::Vector2d(2, 4), Eigen::Vector2d(-2, 8));
  const QpSolution s = SolveOk(p);
  ASSERT_EQ(s.summary.status, SolveStatus::kSolved) << s.summary.BriefReport();
  EXPECT_NEAR(s.z[0], 1.0, Tol());
  EXPECT_NEAR(s.z[1], -2.0, Tol());
  EXPECT_NEAR(s.summary.objective, -0.5 * 2 - 0.5 * 16, Tol());
}

TEST_P(QpBackends, ActiveVariableBounds) {
  // min (z0 - 2)^2 + (z1 + 3)^2 with z0 <= 1, z1 >= -1: z = (1, -1), y_x = (2, -4).
  QpProblem p = Diagonal(Eigen::Vector2d(2, 2), Eigen::Vector2d(-4, 6));
  p.lower_x = Eigen::Vector2d(-kInf, -1);
  p.upper_x = Eigen::Vector2d(1, kInf);
  const QpSolution s = SolveOk(p);
  ASSERT_EQ(s.summary.status, SolveStatus::kSolved);
  EXPECT_NEAR(s.z[0], 1.0, Tol());
  EXPECT_NEAR(s.z[1], -1.0, Tol());
  // Stationarity H z + g + y_x = 0: y_x = -(2*1 - 4, 2*(-1) + 6) = (2, -4).
  EXPECT_NEAR(s.y_x[0], 2.0, 1e3 * Tol());
  EXPECT_NEAR(s.y_x[1], -4.0, 1e3 * Tol());
}

TEST_P(QpBackends, EqualityRow) {
  // min z0^2 + z1^2 s.t. z0 + z1 = 2 -> (1, 1), y = -2.
  QpProblem p = Diagonal(Eigen::Vector2d(2, 2), Eigen::Vector2d(0, 0));
  AddRow(&p, {1, 1}, 2, 2);
  const QpSolution s = SolveOk(p);
  ASSERT_EQ(s.summary.status, SolveStatus::kSolved);
  EXPECT_NEAR(s.z[0], 1.0, Tol());
  EXPECT_NEAR(s.z[1], 1.0, Tol());
  EXPECT_NEAR(s.y_a[0], -2.0, 1e3 * Tol());
}

TEST_P(QpBackends, DegenerateActiveSet) {
  // min (z0-1)^2 + (z1-1)^2 s.t. z0 + z1 <= 1 (three times, scaled), z0 <= 0.5,
  // z1 <= 0.5, 2 z0 + z1 <= 1.5: the optimum (0.5, 0.5) has six active rows
  // in two dimensions.
  QpProblem p = Diagonal(Eigen::Vector2d(2, 2), Eigen::Vector2d(-2, -2));
  AddRow(&p, {1, 1}, -kInf, 1);
  AddRow(&p, {2, 2}, -kInf, 2);
  AddRow(&p, {1, 1}, -5, 1);
  AddRow(&p, {1, 0}, -kInf, 0.5);
  AddRow(&p, {0, 1}, -kInf, 0.5);
  AddRow(&p, {2, 1}, -kInf, 1.5);
  const QpSolution s = SolveOk(p);
  ASSERT_EQ(s.summary.status, SolveStatus::kSolved) << s.summary.BriefReport();
  EXPECT_NEAR(s.z[0], 0.5, Tol());
  EXPECT_NEAR(s.z[1], 0.5, Tol());
  QpSummary k;
  EXPECT_LT(KktResidual(p, s, &k), 1e3 * Tol());
}

TEST_P(QpBackends, Infeasible) {
  // z0 + z1 >= 2 and z0 + z1 <= 1 (as two separate rows): no point.
  QpProblem p = Diagonal(Eigen::Vector2d(1, 1), Eigen::Vector2d(0, 0));
  AddRow(&p, {1, 1}, 2, kInf);
  AddRow(&p, {1, 1}, -kInf, 1);
  const QpSolution s = SolveOk(p);
  EXPECT_EQ(s.summary.status, SolveStatus::kInfeasible) << s.summary.BriefReport();
}

TEST_P(QpBackends, InfeasibleAgainstBounds) {
  // z in [0, 1]^2 but z0 + z1 >= 3.
  QpProblem p = Diagonal(Eigen::Vector2d(1, 1), Eigen::Vector2d(1, 1));
  p.lower_x = Eigen::Vector2d(0, 0);
  p.upper_x = Eigen::Vector2d(1, 1);
  AddRow(&p, {1, 1}, 3, kInf);
  const QpSolution s = SolveOk(p);
  EXPECT_EQ(s.summary.status, SolveStatus::kInfeasible) << s.summary.BriefReport();
}

TEST_P(QpBackends, RandomProblemsHaveTheKnownOutcome) {
  std::mt19937_64 rng(20261214);
  int checked = 0;
  for (int trial = 0; trial < (GetParam() == "active_set" ? 400 : 40); ++trial) {
    const auto kind = static_cast<RandomQpKind>(trial % 4);
    const int n = 5 + trial % 36;
    const RandomQp q = GenerateRandomQp(n, kind, rng);
    const QpSolution s = SolveOk(q.problem);
    ASSERT_EQ(s.summary.status, q.expected_status)
        << ToString(kind) << " trial " << trial << ": " << s.summary.BriefReport();
    if (q.expected_status != SolveStatus::kSolved) continue;
    QpSummary k;
    EXPECT_LT(KktResidual(q.problem, s, &k), GetParam() == "active_set" ? 1e-8 : 1e-5)
        << ToString(kind) << " trial " << trial << ": " << s.summary.BriefReport();
    if (q.known_solution.size() > 0) {
      EXPECT_LT((s.z - q.known_solution).lpNorm<Eigen::Infinity>(), 1e2 * Tol())
          << ToString(kind) << " trial " << trial;
    }
    ++checked;
  }
  EXPECT_GT(checked, 0);
}

INSTANTIATE_TEST_SUITE_P(Backends, QpBackends, ::testing::Values("active_set", "ipopt"),
                         [](const auto& info) { return info.param; });

TEST(QpAgreement, ActiveSetAndIpoptAgreeOnRandomProblems) {
  std::mt19937_64 rng(7);
  ActiveSetQpSolver as;
  IpoptQpSolver ip;
  for (int trial = 0; trial < 60; ++trial) {
    const auto kind = trial % 2 ? RandomQpKind::kFeasible : RandomQpKind::kDegenerate;
    const RandomQp q = GenerateRandomQp(10 + trial % 30, kind, rng);
    QpSolution a, b;
    ASSERT_TRUE(as.Solve(q.problem, {}, &a).ok());
    ASSERT_TRUE(ip.Solve(q.problem, {}, &b).ok());
    ASSERT_EQ(a.summary.status, SolveStatus::kSolved);
    ASSERT_EQ(b.summary.status, SolveStatus::kSolved) << b.summary.BriefReport();
    EXPECT_LT((a.z - b.z).lpNorm<Eigen::Infinity>(), 1e-6) << "trial " << trial;
    EXPECT_NEAR(a.summary.objective, b.summary.objective,
                1e-6 * (1.0 + std::abs(a.summary.objective)));
  }
}

TEST(ActiveSet, WarmStartReusesTheActiveSet) {
  // A sequence of slowly changing problems (as in MPC): warm starts reach the same
  // solution in fewer iterations.
  std::mt19937_64 rng(3);
  RandomQp q = GenerateRandomQp(40, RandomQpKind::kKnownSolution, rng);
  ActiveSetQpSolver warm, cold;
  QpOptions cold_options;
  cold_options.warm_start = false;
  int warm_iterations = 0, cold_iterations = 0;
  for (int k = 0; k < 20; ++k) {
    q.problem.g += 1e-3 * Eigen::VectorXd::Ones(q.problem.g.size());
    QpSolution a, b;
    ASSERT_TRUE(warm.Solve(q.problem, {}, &a).ok());
    ASSERT_TRUE(cold.Solve(q.problem, cold_options, &b).ok());
    ASSERT_EQ(a.summary.status, SolveStatus::kSolved);
    EXPECT_EQ(a.summary.warm_started, k > 0);
    EXPECT_FALSE(b.summary.warm_started);
    EXPECT_LT((a.z - b.z).lpNorm<Eigen::Infinity>(), 1e-9);
    if (k > 0) {
      warm_iterations += a.summary.iterations;
      cold_iterations += b.summary.iterations;
    }
  }
  EXPECT_LT(warm_iterations, cold_iterations / 2);
}

TEST(ActiveSet, WarmStartFromAWrongActiveSetStillSolves) {
  std::mt19937_64 rng(11);
  ActiveSetQpSolver solver;
  for (int k = 0; k < 30; ++k) {  // unrelated problems of the same n, warm-started
    const RandomQp q = GenerateRandomQp(20, static_cast<RandomQpKind>(k % 3), rng);
    QpSolution s;
    ASSERT_TRUE(solver.Solve(q.problem, {}, &s).ok());
    ASSERT_EQ(s.summary.status, SolveStatus::kSolved) << s.summary.BriefReport();
    QpSummary r;
    EXPECT_LT(KktResidual(q.problem, s, &r), 1e-8);
  }
}

TEST(ActiveSet, NonConvexHessianIsReported) {
  QpProblem p = Diagonal(Eigen::Vector2d(1, -1), Eigen::Vector2d(0, 0));
  ActiveSetQpSolver solver;
  QpSolution s;
  ASSERT_TRUE(solver.Solve(p, {}, &s).ok());
  EXPECT_EQ(s.summary.status, SolveStatus::kNonConvex);
  // Positive semidefinite but singular: also not strictly convex.
  p = Diagonal(Eigen::Vector2d(1, 0), Eigen::Vector2d(0, 0));
  ASSERT_TRUE(solver.Solve(p, {}, &s).ok());
  EXPECT_EQ(s.summary.status, SolveStatus::kNonConvex);
}

TEST(ActiveSet, IterationLimitIsReported) {
  std::mt19937_64 rng(5);
  const RandomQp q = GenerateRandomQp(40, RandomQpKind::kKnownSolution, rng);
  ActiveSetQpSolver solver;
  QpOptions o;
  o.max_iterations = 1;
  QpSolution s;
  ASSERT_TRUE(solver.Solve(q.problem, o, &s).ok());
  EXPECT_EQ(s.summary.status, SolveStatus::kMaxIterations);
  EXPECT_LE(s.summary.iterations, 1);
}

TEST(ActiveSet, TimeLimitIsReported) {
  std::mt19937_64 rng(5);
  const RandomQp q = GenerateRandomQp(40, RandomQpKind::kKnownSolution, rng);
  ActiveSetQpSolver solver;
  QpOptions o;
  o.time_limit_s = 1e-12;  // already over by the time the first iteration starts
  o.warm_start = false;
  QpSolution s;
  ASSERT_TRUE(solver.Solve(q.problem, o, &s).ok());
  EXPECT_EQ(s.summary.status, SolveStatus::kTimeLimit);
}

TEST(Ipopt, BackendOptionsArePassedAndCheckedByIpopt) {
  QpProblem p = Diagonal(Eigen::Vector2d(2, 2), Eigen::Vector2d(-2, -2));
  IpoptQpSolver solver;
  QpOptions o;
  o.backend_options = {{"mu_strategy", std::string("monotone")}};
  QpSolution s;
  Error e = solver.Solve(p, o, &s);
  ASSERT_TRUE(e.ok()) << e.message;
  EXPECT_EQ(s.summary.status, SolveStatus::kSolved);
  o.backend_options = {{"no_such_option", 1}};
  e = solver.Solve(p, o, &s);
  EXPECT_EQ(e.code, ErrorCode::kInvalidOption);
  EXPECT_NE(e.message.find("no_such_option"), std::string::npos) << e.message;
}

}  // namespace
}  // namespace strnav::opt
