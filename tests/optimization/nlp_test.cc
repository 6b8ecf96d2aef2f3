// NLP backends on problems with known optima: Hock-Schittkowski 71 (Ipopt with and
// without an exact Hessian, NLopt SLSQP and COBYLA) and a bounded Rosenbrock
// (derivative-free and global NLopt algorithms).
#include <cmath>

#include <gtest/gtest.h>

#include "strnav/optimization/ipopt_backend.h"
#include "strnav/optimization/nlopt_backend.h"

namespace strnav::opt {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// HS71: min x0 x3 (x0 + x1 + x2) + x2  s.t. x0 x1 x2 x3 >= 25, |x|^2 = 40, 1 <= x <= 5.
NlpProblem Hs71(bool with_hessian) {
  NlpProblem p;
  p.x0 = Eigen::Vector4d(1, 5, 5, 1);
  p.x_lower = Eigen::Vector4d::Constant(1);
  p.x_upper = Eigen::Vector4d::Constant(5);
  p.c_lower = Eigen::Vector2d(25, 40);
  p.c_upper = Eigen::Vector2d(kInf, 40);
  p.objective = [](const ConstVectorRef& x, double* f) {
    *f = x[0] * x[3] * (x[0] + x[1] + x[2]) + x[2];
    return true;
  };
  p.gradient = [](const ConstVectorRef& x, VectorRef g) {
    g[0] = x[3] * (2 * x[0] + x[1] + x[2]);
    g[1] = x[0] * x[3];
    g[2] = x[0] * x[3] + 1;
    g[3] = x[0] * (x[0] + x[1] + x[2]);
    return true;
  };
  p.constraints = [](const ConstVectorRef& x, VectorRef c) {
    c[0] = x[0] * x[1] * x[2] * x[3];
    c[1] = x.squaredNorm();
    return true;
  };
  for (int i = 0; i < 2; ++i) {
    for (int j = 0; j < 4; ++j) {
      p.jacobian_rows.push_back(i);
      p.jacobian_cols.push_back(j);
    }
  }
  p.jacobian = [](const ConstVectorRef& x, VectorRef v) {
    v << x[1] * x[2] * x[3], x[0] * x[2] * x[3], x[0] * x[1] * x[3], x[0] * x[1] * x[2], 2 * x[0],
        2 * x[1], 2 * x[2], 2 * x[3];
    return true;
  };
  if (with_hessian) {
    for (int i = 0; i < 4; ++i) {
      for (int j = 0; j <= i; ++j) {
        p.hessian_rows.push_back(i);
        p.hessian_cols.push_back(j);
      }
    }
    p.hessian = [](const ConstVectorRef& x, double s, const ConstVectorRef& l, VectorRef v) {
      Eigen::Matrix4d h = Eigen::Matrix4d::Zero();  // lower triangle
      h(0, 0) = s * 2 * x[3];
      h(1, 0) = s * x[3];
      h(2, 0) = s * x[3];
      h(3, 0) = s * (2 * x[0] + x[1] + x[2]);
      h(3, 1) = s * x[0];
      h(3, 2) = s * x[0];
      h(1, 0) += l[0] * x[2] * x[3];
      h(2, 0) += l[0] * x[1] * x[3];
      h(3, 0) += l[0] * x[1] * x[2];
      h(2, 1) += l[0] * x[0] * x[3];
      h(3, 1) += l[0] * x[0] * x[2];
      h(3, 2) += l[0] * x[0] * x[1];
      for (int i = 0; i < 4; ++i) h(i, i) += 2 * l[1];
      int k = 0;
      for (int i = 0; i < 4; ++i)
        for (int j = 0; j <= i; ++j) v[k++] = h(i, j);
      return true;
    };
  }
  return p;
}

const Eigen::Vector4d kHs71Optimum(1.0, 4.74299963, 3.82114998, 1.37940829);
constexpr double kHs71Objective = 17.0140173;

TEST(IpoptNlp, Hs71WithExactHessian) {
  IpoptNlpSolver solver;
  NlpSolution s;
  const Error e = solver.Solve(Hs71(true), {}, &s);
  ASSERT_TRUE(e.ok()) << e.message;
  ASSERT_EQ(s.summary.status, SolveStatus::kSolved) << s.summary.BriefReport();
  EXPECT_LT((s.x - kHs71Optimum).norm(), 1e-6);
  EXPECT_NEAR(s.summary.objective, kHs71Objective, 1e-6);
  EXPECT_LT(s.summary.constraint_violation, 1e-6);  // Ipopt relaxes bounds by 1e-8
  EXPECT_GT(s.summary.iterations, 0);
  EXPECT_LT(s.lambda[0], 0.0);  // lower bound of the product is active
}

TEST(IpoptNlp, Hs71WithQuasiNewton) {
  IpoptNlpSolver solver;
  NlpSolution s;
  ASSERT_TRUE(solver.Solve(Hs71(false), {}, &s).ok());
  ASSERT_EQ(s.summary.status, SolveStatus::kSolved) << s.summary.BriefReport();
  EXPECT_LT((s.x - kHs71Optimum).norm(), 1e-5);
}

TEST(IpoptNlp, WarmStartFromTheSolutionTakesFewIterations) {
  IpoptNlpSolver solver;
  NlpOptions o;
  o.warm_start = true;
  NlpSolution cold, warm;
  ASSERT_TRUE(solver.Solve(Hs71(true), o, &cold).ok());
  NlpProblem p = Hs71(true);
  p.x0 = cold.x;
  ASSERT_TRUE(solver.Solve(p, o, &warm).ok());
  ASSERT_EQ(warm.summary.status, SolveStatus::kSolved) << warm.summary.BriefReport();
  EXPECT_LT((warm.x - kHs71Optimum).norm(), 1e-6);
  EXPECT_LT(warm.summary.iterations, cold.summary.iterations);
}

TEST(IpoptNlp, WarmStartFromGivenMultipliers) {
  // Multipliers handed in with the problem (as a receding-horizon controller shifts
  // them) are used on a fresh solver; without warm_start they are ignored.
  IpoptNlpSolver first;
  NlpSolution cold;
  ASSERT_TRUE(first.Solve(Hs71(true), {}, &cold).ok());
  ASSERT_EQ(cold.summary.status, SolveStatus::kSolved);
  NlpProblem p = Hs71(true);
  p.x0 = cold.x;
  p.lambda0 = cold.lambda;
  p.bound_multipliers0 = cold.bound_multipliers;
  NlpOptions o;
  o.warm_start = true;
  IpoptNlpSolver fresh;
  NlpSolution warm, plain;
  ASSERT_TRUE(fresh.Solve(p, o, &warm).ok());
  ASSERT_EQ(warm.summary.status, SolveStatus::kSolved) << warm.summary.BriefReport();
  EXPECT_LT((warm.x - kHs71Optimum).norm(), 1e-6);
  IpoptNlpSolver other;
  ASSERT_TRUE(other.Solve(p, {}, &plain).ok());
  EXPECT_LT(warm.summary.iterations, plain.summary.iterations);
  // Wrong sizes: not a warm start from them (and no error).
  p.lambda0.resize(1);
  IpoptNlpSolver third;
  NlpSolution s;
  ASSERT_TRUE(third.Solve(p, o, &s).ok());
  EXPECT_EQ(s.summary.status, SolveStatus::kSolved);
}

TEST(IpoptNlp, IterationLimitAndEvaluationFailure) {
  IpoptNlpSolver solver;
  NlpOptions o;
  o.max_iterations = 2;
  NlpSolution s;
  ASSERT_TRUE(solver.Solve(Hs71(true), o, &s).ok());
  EXPECT_EQ(s.summary.status, SolveStatus::kMaxIterations);
  NlpProblem p = Hs71(true);
  p.objective = [](const ConstVectorRef&, double* f) {
    *f = std::nan("");
    return true;
  };
  ASSERT_TRUE(solver.Solve(p, {}, &s).ok());
  EXPECT_NE(s.summary.status, SolveStatus::kSolved) << s.summary.BriefReport();
}

TEST(NloptNlp, Hs71WithSlsqpAndCobyla) {
  NloptSolver solver;
  for (const char* algorithm : {"slsqp", "cobyla"}) {
    NlpOptions o;
    o.algorithm = algorithm;
    o.tolerance = std::string(algorithm) == "slsqp" ? 1e-10 : 1e-7;  // COBYLA stalls below
    o.max_iterations = 20000;
    NlpSolution s;
    const Error e = solver.Solve(Hs71(false), o, &s);
    ASSERT_TRUE(e.ok()) << e.message;
    if (std::string(algorithm) == "slsqp") {
      ASSERT_EQ(s.summary.status, SolveStatus::kSolved) << s.summary.BriefReport();
    } else {  // COBYLA reaches the optimum but keeps sampling around it on HS71
      ASSERT_TRUE(s.summary.status == SolveStatus::kSolved ||
                  s.summary.status == SolveStatus::kMaxIterations)
          << s.summary.BriefReport();
    }
    EXPECT_LT((s.x - kHs71Optimum).norm(), 1e-4) << algorithm;
    EXPECT_NEAR(s.summary.objective, kHs71Objective, 1e-5) << algorithm;
  }
}

// HS71 with its Jacobian given as triplets out of row order, with d c0 / d x2 split into
// two entries that must be summed (the triplet convention), and the structural zero-free
// rows interleaved: a backend that assumed row-major, duplicate-free triplets would
// solve a different problem.
NlpProblem Hs71ShuffledTriplets() {
  NlpProblem p = Hs71(false);
  // (row, col) pairs; entry 8 repeats (0, 2).
  p.jacobian_rows = {1, 0, 1, 0, 1, 0, 1, 0, 0};
  p.jacobian_cols = {3, 2, 0, 1, 2, 0, 1, 3, 2};
  p.jacobian = [](const ConstVectorRef& x, VectorRef v) {
    const double dc0_dx2 = x[0] * x[1] * x[3];
    v << 2 * x[3], 0.25 * dc0_dx2, 2 * x[0], x[0] * x[2] * x[3], 2 * x[2], x[1] * x[2] * x[3],
        2 * x[1], x[0] * x[1] * x[2], 0.75 * dc0_dx2;
    return true;
  };
  return p;
}

TEST(NlpBackends, SparseTripletsInAnyOrderWithDuplicates) {
  NloptSolver nlopt;
  IpoptNlpSolver ipopt;
  for (NlpSolver* solver : {static_cast<NlpSolver*>(&nlopt), static_cast<NlpSolver*>(&ipopt)}) {
    NlpOptions o;
    if (solver == &nlopt) {
      o.algorithm = "slsqp";
      o.tolerance = 1e-10;
      o.max_iterations = 20000;
    }
    NlpSolution s;
    const Error e = solver->Solve(Hs71ShuffledTriplets(), o, &s);
    ASSERT_TRUE(e.ok()) << e.message;
    ASSERT_EQ(s.summary.status, SolveStatus::kSolved) << s.summary.BriefReport();
    EXPECT_LT((s.x - kHs71Optimum).norm(), 1e-4) << s.summary.backend;
    EXPECT_NEAR(s.summary.objective, kHs71Objective, 1e-5) << s.summary.backend;
  }
}

NlpProblem Rosenbrock() {
  NlpProblem p;
  p.x0 = Eigen::Vector2d(-1.2, 1.0);
  p.x_lower = Eigen::Vector2d(-2, -2);
  p.x_upper = Eigen::Vector2d(2, 2);
  p.objective = [](const ConstVectorRef& x, double* f) {
    *f = 100 * std::pow(x[1] - x[0] * x[0], 2) + std::pow(1 - x[0], 2);
    return true;
  };
  p.gradient = [](const ConstVectorRef& x, VectorRef g) {
    g[0] = -400 * x[0] * (x[1] - x[0] * x[0]) - 2 * (1 - x[0]);
    g[1] = 200 * (x[1] - x[0] * x[0]);
    return true;
  };
  return p;
}

TEST(NloptNlp, DerivativeFreeAlgorithmsFindTheRosenbrockMinimum) {
  NloptSolver solver;
  for (const char* algorithm : {"bobyqa", "neldermead", "sbplx", "LN_BOBYQA"}) {
    NlpOptions o;
    o.algorithm = algorithm;
    o.tolerance = 1e-12;
    o.max_iterations = 20000;
    NlpSolution s;
    const Error e = solver.Solve(Rosenbrock(), o, &s);
    ASSERT_TRUE(e.ok()) << e.message;
    EXPECT_EQ(s.summary.status, SolveStatus::kSolved) << algorithm << s.summary.BriefReport();
    EXPECT_LT((s.x - Eigen::Vector2d(1, 1)).norm(), 1e-3) << algorithm;
  }
}

TEST(NloptNlp, GlobalAlgorithmIsDeterministicForASeed) {
  NloptSolver solver;
  NlpOptions o;
  o.algorithm = "crs2";
  o.max_iterations = 4000;
  o.seed = 9;
  NlpSolution a, b, c;
  ASSERT_TRUE(solver.Solve(Rosenbrock(), o, &a).ok());
  ASSERT_TRUE(solver.Solve(Rosenbrock(), o, &b).ok());
  EXPECT_EQ(a.x, b.x);
  EXPECT_LT(a.summary.objective, 1e-2);
  o.seed = 10;
  ASSERT_TRUE(solver.Solve(Rosenbrock(), o, &c).ok());
  EXPECT_NE(a.x, c.x);
}

TEST(NloptNlp, AlgorithmsRefuseWhatTheyCannotDo) {
  NloptSolver solver;
  NlpSolution s;
  NlpOptions o;
  o.algorithm = "bobyqa";
  Error e = solver.Solve(Hs71(false), o, &s);
  EXPECT_EQ(e.code, ErrorCode::kInvalidOption);
  EXPECT_NE(e.message.find("bobyqa"), std::string::npos) << e.message;
  o.algorithm = "no_such_algorithm";
  e = solver.Solve(Rosenbrock(), o, &s);
  EXPECT_EQ(e.code, ErrorCode::kInvalidOption);
  EXPECT_NE(e.message.find("no_such_algorithm"), std::string::npos) << e.message;
  // NLopt's own short names are looked up without nlopt_algorithm_from_string, whose -1
  // for an unknown name is no nlopt_algorithm (UBSan's enum check stops on it).
  EXPECT_TRUE(NloptSolver::IsAlgorithm("LN_SBPLX"));
  EXPECT_FALSE(NloptSolver::IsAlgorithm("LN_NO_SUCH"));
  o.algorithm = "LN_NELDERMEAD";
  e = solver.Solve(Rosenbrock(), o, &s);
  EXPECT_TRUE(e.ok()) << e.message;
  NlpProblem unbounded = Rosenbrock();
  unbounded.x_upper[0] = kInf;
  o.algorithm = "direct";
  e = solver.Solve(unbounded, o, &s);
  EXPECT_EQ(e.code, ErrorCode::kInvalidOption);
  o.algorithm = "sbplx";
  o.backend_options = {{"no_such_option", 1.0}};
  e = solver.Solve(Rosenbrock(), o, &s);
  EXPECT_EQ(e.code, ErrorCode::kInvalidOption);
  EXPECT_NE(e.message.find("no_such_option"), std::string::npos) << e.message;
}

TEST(NlpValidation, EachInvalidField) {
  auto expect = [](const NlpProblem& p, ErrorCode code, const std::string& field) {
    const Error e = Validate(p);
    EXPECT_EQ(e.code, code) << e.message;
    EXPECT_NE(e.message.find(field), std::string::npos) << e.message;
    IpoptNlpSolver ip;
    NloptSolver nl;
    NlpSolution s;
    EXPECT_EQ(ip.Solve(p, {}, &s).code, code);
    EXPECT_EQ(nl.Solve(p, {}, &s).code, code);
  };
  EXPECT_TRUE(Validate(Hs71(true)).ok());
  NlpProblem p = Hs71(true);
  p.x_lower.resize(3);
  expect(p, ErrorCode::kDimensionMismatch, "x_lower");
  p = Hs71(true);
  p.c_upper.resize(1);
  expect(p, ErrorCode::kDimensionMismatch, "c_upper");
  p = Hs71(true);
  p.x0[2] = std::nan("");
  expect(p, ErrorCode::kNonFinite, "x0[2]");
  p = Hs71(true);
  p.x_lower[1] = 6;
  expect(p, ErrorCode::kInvalidBounds, "x_lower[1]");
  p = Hs71(true);
  p.c_lower[0] = std::nan("");
  expect(p, ErrorCode::kNonFinite, "c_lower[0]");
  p = Hs71(true);
  p.objective = nullptr;
  expect(p, ErrorCode::kMissingFunction, "objective");
  p = Hs71(true);
  p.gradient = nullptr;
  expect(p, ErrorCode::kMissingFunction, "gradient");
  p = Hs71(true);
  p.constraints = nullptr;
  expect(p, ErrorCode::kMissingFunction, "constraints");
  p = Hs71(true);
  p.jacobian = nullptr;
  expect(p, ErrorCode::kMissingFunction, "jacobian");
  p = Hs71(true);
  p.jacobian_cols[3] = 4;
  expect(p, ErrorCode::kInvalidStructure, "jacobian entry 3");
  p = Hs71(true);
  p.jacobian_cols.pop_back();
  expect(p, ErrorCode::kInvalidStructure, "jacobian_rows");
  p = Hs71(true);
  std::swap(p.hessian_rows[1], p.hessian_cols[1]);
  expect(p, ErrorCode::kInvalidStructure, "above the diagonal");
  p = Hs71(true);
  p.hessian = nullptr;
  expect(p, ErrorCode::kMissingFunction, "hessian");

  NlpOptions o;
  o.tolerance = 0;
  EXPECT_EQ(Validate(o).code, ErrorCode::kInvalidOption);
  o = {};
  o.max_iterations = 0;
  EXPECT_NE(Validate(o).message.find("max_iterations"), std::string::npos);
  o = {};
  o.constraint_tolerance = 2;
  EXPECT_NE(Validate(o).message.find("constraint_tolerance"), std::string::npos);
  o = {};
  o.time_limit_s = -1;
  EXPECT_NE(Validate(o).message.find("time_limit_s"), std::string::npos);
}

}  // namespace
}  // namespace strnav::opt
