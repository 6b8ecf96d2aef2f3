#include "strnav/optimization/ltv_mpc.h"

#include <cmath>
#include <limits>
#include <random>

#include <gtest/gtest.h>
#include <Eigen/Cholesky>

#include "strnav/optimization/active_set_qp.h"

namespace strnav::opt {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

Eigen::MatrixXd RandomMatrix(std::mt19937_64& rng, int r, int c, double scale) {
  std::normal_distribution<double> n(0.0, scale);
  Eigen::MatrixXd m(r, c);
  for (int i = 0; i < r; ++i)
    for (int j = 0; j < c; ++j) m(i, j) = n(rng);
  return m;
}

Eigen::MatrixXd RandomSpd(std::mt19937_64& rng, int n) {
  const Eigen::MatrixXd m = RandomMatrix(rng, n, n, 1.0);
  return m * m.transpose() + 0.5 * Eigen::MatrixXd::Identity(n, n);
}

// A random LTV problem with every feature on: affine terms, per-step Q, offsets,
// R_delta, input bounds and coupling rows like |omega| <= k v.
LtvMpcProblem RandomProblem(uint64_t seed, int N = 8, int nx = 3, int nu = 2) {
  std::mt19937_64 rng(seed);
  LtvMpcProblem p;
  p.x0 = RandomMatrix(rng, nx, 1, 1.0);
  for (int k = 0; k < N; ++k) {
    p.A.push_back(Eigen::MatrixXd::Identity(nx, nx) + RandomMatrix(rng, nx, nx, 0.1));
    p.B.push_back(RandomMatrix(rng, nx, nu, 0.3));
    p.c.push_back(RandomMatrix(rng, nx, 1, 0.05));
    p.Q.push_back(RandomSpd(rng, nx));
    p.offset.push_back(RandomMatrix(rng, nu, 1, 0.2));
  }
  p.R = RandomSpd(rng, nu) * 0.1;
  p.R_delta = RandomSpd(rng, nu) * 0.3;
  p.previous_input = Eigen::VectorXd::Constant(nu, 0.05);  // inside every constraint
  p.input_lower = Eigen::VectorXd::Constant(nu, -0.4);
  p.input_upper = Eigen::VectorXd::Constant(nu, 0.5);
  p.input_rows = Eigen::MatrixXd::Zero(2, nu);
  p.input_rows(0, 0) = -0.8;  // omega - 0.8 v <= 0.1 and -omega - 0.8 v <= 0.1
  p.input_rows(0, 1) = 1.0;
  p.input_rows(1, 0) = -0.8;
  p.input_rows(1, 1) = -1.0;
  p.input_rows_lower = Eigen::VectorXd::Constant(2, -kInf);
  p.input_rows_upper = Eigen::VectorXd::Constant(2, 0.1);
  p.increment_lower = Eigen::VectorXd::Constant(nu, -0.15);
  p.increment_upper = Eigen::VectorXd::Constant(nu, 0.15);
  return p;
}

TEST(LtvMpc, CondensedObjectiveEqualsTheSimulatedCost) {
  for (uint64_t seed = 1; seed <= 5; ++seed) {
    const LtvMpcProblem p = RandomProblem(seed);
    for (MpcVariables v : {MpcVariables::kInputs, MpcVariables::kIncrements}) {
      QpProblem qp;
      ASSERT_TRUE(Condense(p, v, &qp).ok());
      ASSERT_TRUE(Validate(qp).ok()) << Validate(qp).message;
      std::mt19937_64 rng(seed + 100);
      const Eigen::VectorXd z0 = Eigen::VectorXd::Zero(qp.num_variables());
      const auto u_of = [&](const Eigen::VectorXd& z) {
        Eigen::VectorXd w = ActualInputs(p, v, z);
        for (int k = 0; k < p.horizon(); ++k) w.segment(k * 2, 2) -= p.offset[k];
        return w;
      };
      const double j0 = MpcCost(p, u_of(z0));
      for (int trial = 0; trial < 20; ++trial) {
        const Eigen::VectorXd z = RandomMatrix(rng, qp.num_variables(), 1, 1.0);
        const double expect = MpcCost(p, u_of(z)) - j0;
        EXPECT_NEAR(qp.Objective(z), expect, 1e-9 * (1.0 + std::abs(expect)));
      }
    }
  }
}

// Solves p in both variable forms: the actual inputs into w[0] (kInputs) and w[1]
// (kIncrements), the active constraints of each into active[].
void SolveBothForms(const LtvMpcProblem& p, Eigen::VectorXd w[2], int active[2]) {
  for (int i = 0; i < 2; ++i) {
    const MpcVariables v = i == 0 ? MpcVariables::kInputs : MpcVariables::kIncrements;
    QpProblem qp;
    ASSERT_TRUE(Condense(p, v, &qp).ok());
    ActiveSetQpSolver solver;
    QpSolution sol;
    ASSERT_TRUE(solver.Solve(qp, {}, &sol).ok());
    ASSERT_EQ(sol.summary.status, SolveStatus::kSolved) << sol.summary.BriefReport();
    w[i] = ActualInputs(p, v, sol.z);
    active[i] = sol.summary.active_constraints;
  }
}

TEST(LtvMpc, InputAndIncrementFormsHaveTheSameOptimum) {
  for (uint64_t seed = 11; seed <= 20; ++seed) {
    const LtvMpcProblem p = RandomProblem(seed, 12);
    Eigen::VectorXd w[2];
    int active[2] = {0, 0};
    SolveBothForms(p, w, active);
    if (HasFatalFailure()) return;
    EXPECT_LT((w[0] - w[1]).lpNorm<Eigen::Infinity>(), 1e-7) << "seed " << seed;
    EXPECT_GT(active[0], 0) << "the bounds should bind on these problems";
    // The actual inputs respect the bounds and the coupling rows.
    for (int k = 0; k < p.horizon(); ++k) {
      const Eigen::Vector2d wk = w[0].segment<2>(2 * k);
      EXPECT_GE(wk.minCoeff(), -0.4 - 1e-9);
      EXPECT_LE(wk.maxCoeff(), 0.5 + 1e-9);
      EXPECT_LE((p.input_rows * wk).maxCoeff(), 0.1 + 1e-9);
      const Eigen::Vector2d prev = k == 0 ? Eigen::Vector2d(p.previous_input)
                                          : Eigen::Vector2d(w[0].segment<2>(2 * (k - 1)));
      EXPECT_LE((wk - prev).lpNorm<Eigen::Infinity>(), 0.15 + 1e-9);
    }
  }
}

TEST(LtvMpc, FirstIncrementScaleBoundsOnlyTheFirstStep) {
  // first_increment_scale 0.25: |w_0 - w_{-1}| <= 0.25 * 0.15, the later increments
  // keep 0.15; both forms agree, and the scaled bound is active on some problem.
  bool binds = false;
  for (uint64_t seed = 11; seed <= 20; ++seed) {
    LtvMpcProblem p = RandomProblem(seed, 12);
    p.first_increment_scale = 0.25;
    Eigen::VectorXd w[2];
    int active[2] = {0, 0};
    SolveBothForms(p, w, active);
    if (HasFatalFailure()) return;
    EXPECT_LT((w[0] - w[1]).lpNorm<Eigen::Infinity>(), 1e-7) << "seed " << seed;
    const double first = (w[0].head<2>() - p.previous_input).lpNorm<Eigen::Infinity>();
    EXPECT_LE(first, 0.25 * 0.15 + 1e-9) << "seed " << seed;
    binds = binds || first > 0.25 * 0.15 - 1e-9;
  }
  EXPECT_TRUE(binds);
  LtvMpcProblem bad = RandomProblem(3);
  bad.first_increment_scale = -1.0;
  QpProblem qp;
  EXPECT_NE(Condense(bad, MpcVariables::kInputs, &qp).message.find("first_increment_scale"),
            std::string::npos);
}

TEST(LtvMpc, StepRowsHoldPerStepInBothForms) {
  // Per-step rows G_k w_k <= h_k (here a bound on the first input that tightens along
  // the horizon, w_k[0] + 0.5 w_k[1] <= 0.3 - 0.03 k, and a lower one): both forms
  // agree, every step keeps its own row, and the rows bind.
  bool binds = false;
  for (uint64_t seed = 11; seed <= 20; ++seed) {
    LtvMpcProblem p = RandomProblem(seed, 12);
    for (int k = 0; k < p.horizon(); ++k) {
      Eigen::MatrixXd g(2, 2);
      g << 1.0, 0.5, 0.0, 1.0;
      p.step_rows.push_back(g);
      p.step_rows_lower.push_back(Eigen::Vector2d(-kInf, -0.2 - 0.01 * k));
      p.step_rows_upper.push_back(Eigen::Vector2d(0.3 - 0.03 * k, kInf));
    }
    Eigen::VectorXd w[2];
    int active[2] = {0, 0};
    SolveBothForms(p, w, active);
    if (HasFatalFailure()) return;
    EXPECT_LT((w[0] - w[1]).lpNorm<Eigen::Infinity>(), 1e-7) << "seed " << seed;
    for (int k = 0; k < p.horizon(); ++k) {
      const Eigen::Vector2d gw = p.step_rows[k] * w[0].segment<2>(2 * k);
      EXPECT_LE(gw[0], 0.3 - 0.03 * k + 1e-9) << "seed " << seed << " step " << k;
      EXPECT_GE(gw[1], -0.2 - 0.01 * k - 1e-9) << "seed " << seed << " step " << k;
      EXPECT_LE((p.input_rows * w[0].segment<2>(2 * k)).maxCoeff(), 0.1 + 1e-9);
      binds = binds || gw[0] > 0.3 - 0.03 * k - 1e-9;
    }
  }
  EXPECT_TRUE(binds);
  // Sizes are checked, naming the field.
  LtvMpcProblem bad = RandomProblem(3);
  bad.step_rows.assign(bad.horizon(), Eigen::MatrixXd::Zero(1, 2));
  bad.step_rows_lower.assign(bad.horizon(), Eigen::VectorXd::Zero(1));
  bad.step_rows_upper.assign(bad.horizon(), Eigen::VectorXd::Zero(1));
  EXPECT_TRUE(Validate(bad).ok());
  bad.step_rows[4] = Eigen::MatrixXd::Zero(2, 2);
  EXPECT_NE(Validate(bad).message.find("step_rows[4]"), std::string::npos);
  bad.step_rows[4] = Eigen::MatrixXd::Zero(1, 2);
  bad.step_rows_upper[2][0] = -1.0;
  EXPECT_EQ(Validate(bad).code, ErrorCode::kInvalidBounds);
  EXPECT_NE(Validate(bad).message.find("step_rows_lower[2]"), std::string::npos);
  bad.step_rows_upper.pop_back();
  EXPECT_NE(Validate(bad).message.find("N entries"), std::string::npos);
}

TEST(LtvMpc, AnUnreachablePreviousInputIsInfeasible) {
  LtvMpcProblem p = RandomProblem(5);
  p.previous_input << 1.0, 0.0;  // above input_upper = 0.5, one step moves at most 0.15
  for (MpcVariables v : {MpcVariables::kInputs, MpcVariables::kIncrements}) {
    QpProblem qp;
    ASSERT_TRUE(Condense(p, v, &qp).ok());
    ActiveSetQpSolver solver;
    QpSolution sol;
    ASSERT_TRUE(solver.Solve(qp, {}, &sol).ok());
    EXPECT_EQ(sol.summary.status, SolveStatus::kInfeasible);
  }
}

TEST(LtvMpc, UnconstrainedOptimumHasZeroGradientOfTheCost) {
  LtvMpcProblem p = RandomProblem(7, 10);
  p.input_lower.resize(0);
  p.input_upper.resize(0);
  p.input_rows.resize(0, 2);
  p.increment_lower.resize(0);
  p.increment_upper.resize(0);
  QpProblem qp;
  ASSERT_TRUE(Condense(p, MpcVariables::kInputs, &qp).ok());
  EXPECT_EQ(qp.num_rows(), 0);
  const Eigen::VectorXd z = qp.H.ldlt().solve(-qp.g);
  // Central differences of the simulated cost vanish at the optimum.
  for (int i = 0; i < z.size(); ++i) {
    Eigen::VectorXd a = z, b = z;
    a[i] += 1e-5;
    b[i] -= 1e-5;
    EXPECT_NEAR((MpcCost(p, a) - MpcCost(p, b)) / 2e-5, 0.0, 1e-6);
  }
}

TEST(LtvMpc, ValidationNamesTheField) {
  LtvMpcProblem p = RandomProblem(3);
  QpProblem qp;
  LtvMpcProblem bad = p;
  bad.B[3] = Eigen::MatrixXd::Zero(3, 3);
  EXPECT_NE(Condense(bad, MpcVariables::kInputs, &qp).message.find("B[3] is 3x3"),
            std::string::npos);
  bad = p;
  bad.A[2](1, 1) = NAN;
  EXPECT_EQ(Validate(bad).code, ErrorCode::kNonFinite);
  EXPECT_NE(Validate(bad).message.find("A[2]"), std::string::npos);
  bad = p;
  bad.input_lower[1] = 1.0;
  EXPECT_EQ(Validate(bad).code, ErrorCode::kInvalidBounds);
  EXPECT_NE(Validate(bad).message.find("input_lower[1]"), std::string::npos);
  bad = p;
  bad.previous_input.resize(0);
  EXPECT_NE(Validate(bad).message.find("previous_input"), std::string::npos);
  bad = p;
  bad.Q.resize(3);
  EXPECT_NE(Validate(bad).message.find("Q must hold 1 or N"), std::string::npos);
  bad = p;
  bad.A.clear();
  bad.B.clear();
  EXPECT_EQ(Validate(bad).code, ErrorCode::kDimensionMismatch);
  bad = p;
  bad.increment_upper[0] = -1.0;
  EXPECT_NE(Validate(bad).message.find("increment_lower[0]"), std::string::npos);
  bad = p;
  bad.offset.pop_back();
  EXPECT_NE(Validate(bad).message.find("offset"), std::string::npos);
}

TEST(LtvMpc, InputLagAugmentationMatchesTheLaggedSystem) {
  // x' = A_c x + B_c (p - o), p' = (w - p) / tau per input (input 1 without lag),
  // integrated finely with the commands w_k held over each step, against the
  // augmented model's prediction.
  const int N = 6, nx = 2, nu = 2;
  const double dt = 0.2;
  const Eigen::Vector2d tau(0.15, 0.0), p0(0.4, -0.2);
  Eigen::Matrix2d Ac, Bc;
  Ac << 0.0, 1.0, -0.5, 0.0;
  Bc << 1.0, 0.3, 0.0, 1.0;
  LtvMpcProblem p;
  p.x0 = Eigen::Vector2d(0.1, -0.3);
  p.R = Eigen::Matrix2d::Identity();
  p.Q.push_back(Eigen::Matrix2d::Identity());
  std::vector<Eigen::Vector2d> w(N);
  for (int k = 0; k < N; ++k) {
    // The exact discretization of the lag-free system for held inputs (the series
    // of exp(A_c dt) and its integral), so that only the lag's treatment differs.
    Eigen::Matrix2d Ad = Eigen::Matrix2d::Identity(), term = Eigen::Matrix2d::Identity();
    Eigen::Matrix2d Bint = Eigen::Matrix2d::Identity() * dt, tb = Eigen::Matrix2d::Identity() * dt;
    for (int i = 1; i < 20; ++i) {
      term = term * Ac * dt / i;
      Ad += term;
      tb = tb * Ac * dt / (i + 1);
      Bint += tb;
    }
    p.A.push_back(Ad);
    p.B.push_back(Bint * Bc);
    p.offset.push_back(Eigen::Vector2d(0.3 - 0.05 * k, 0.1 * k));
    w[k] = Eigen::Vector2d(1.0 - 0.2 * k, 0.5 * std::sin(k));
  }
  LtvMpcProblem aug;
  ASSERT_TRUE(AugmentWithInputLag(p, tau, dt, p0, &aug).ok());
  EXPECT_EQ(aug.num_states(), nx + nu);
  EXPECT_EQ(aug.num_inputs(), nu);
  Eigen::VectorXd u(N * nu);
  for (int k = 0; k < N; ++k) u.segment<2>(nu * k) = w[k] - p.offset[k];
  const Eigen::VectorXd pred = PredictStates(aug, u);
  // Fine RK4 of the continuous system.
  Eigen::Vector4d s;
  s << p.x0, p0;
  const int sub = 2000;
  const double h = dt / sub;
  for (int k = 0; k < N; ++k) {
    auto f = [&](const Eigen::Vector4d& y) {
      Eigen::Vector4d d;
      Eigen::Vector2d act = y.tail<2>();
      act[1] = w[k][1];  // no lag on input 1: the command acts at once
      d.head<2>() = Ac * y.head<2>() + Bc * (act - p.offset[k]);
      d[2] = (w[k][0] - y[2]) / tau[0];
      d[3] = 0.0;
      return d;
    };
    for (int i = 0; i < sub; ++i) {
      const Eigen::Vector4d k1 = f(s), k2 = f(s + 0.5 * h * k1), k3 = f(s + 0.5 * h * k2),
                            k4 = f(s + h * k3);
      s += h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4);
    }
    s[3] = w[k][1];
    const Eigen::VectorXd xk = pred.segment(k * (nx + nu), nx + nu);
    EXPECT_NEAR(xk[2], s[2], 1e-9) << "lag state, step " << k;  // exact for held inputs
    EXPECT_NEAR(xk[3], s[3], 1e-12) << "no lag: the command, step " << k;
    // The state: the averaged input is exact for an integrator and second order in
    // dt otherwise (A_c couples x to the lag's shape within the step).
    EXPECT_NEAR(xk[0], s[0], 5e-3) << "step " << k;
    EXPECT_NEAR(xk[1], s[1], 5e-3) << "step " << k;
  }
  // Without lags the augmented model predicts the original states.
  ASSERT_TRUE(AugmentWithInputLag(p, Eigen::Vector2d::Zero(), dt, p0, &aug).ok());
  const Eigen::VectorXd x0 = PredictStates(p, u), x1 = PredictStates(aug, u);
  for (int k = 0; k < N; ++k) {
    EXPECT_LT((x1.segment(k * (nx + nu), nx) - x0.segment(k * nx, nx)).norm(), 1e-12);
  }
  // Bad input names what is wrong.
  EXPECT_NE(AugmentWithInputLag(p, Eigen::Vector3d::Zero(), dt, p0, &aug).message.find("tau_s"),
            std::string::npos);
  EXPECT_NE(
      AugmentWithInputLag(p, Eigen::Vector2d(-1.0, 0.0), dt, p0, &aug).message.find("tau_s[0]"),
      std::string::npos);
  EXPECT_FALSE(AugmentWithInputLag(p, tau, 0.0, p0, &aug).ok());
}

TEST(LtvMpc, InputLagOfAnIntegratorIsExact) {
  // x' = p - o with p lagging w: the averaged input b p_k + (1 - b) w_k is the exact
  // mean of the lag's response over the step, so x is exact too.
  const double tau = 0.4, dt = 0.2;
  const LagCoefficients l = InputLagCoefficients(tau, dt);
  EXPECT_NEAR(l.a, std::exp(-0.5), 1e-15);
  EXPECT_NEAR(l.b, 2.0 * (1.0 - std::exp(-0.5)), 1e-15);
  EXPECT_EQ(InputLagCoefficients(0.0, dt).a, 0.0);
  LtvMpcProblem p;
  p.x0 = Eigen::VectorXd::Zero(1);
  p.R = Eigen::MatrixXd::Identity(1, 1);
  p.Q.push_back(Eigen::MatrixXd::Identity(1, 1));
  for (int k = 0; k < 3; ++k) {
    p.A.push_back(Eigen::MatrixXd::Identity(1, 1));
    p.B.push_back(Eigen::MatrixXd::Constant(1, 1, dt));
  }
  LtvMpcProblem aug;
  ASSERT_TRUE(
      AugmentWithInputLag(p, Eigen::VectorXd::Constant(1, tau), dt, Eigen::VectorXd::Zero(1), &aug)
          .ok());
  const Eigen::VectorXd x = PredictStates(aug, Eigen::VectorXd::Ones(3));  // a unit step
  for (int k = 1; k <= 3; ++k) {
    const double t = k * dt;  // x(t) = t - tau (1 - exp(-t / tau))
    EXPECT_NEAR(x[2 * (k - 1)], t - tau * (1.0 - std::exp(-t / tau)), 1e-14);
    EXPECT_NEAR(x[2 * (k - 1) + 1], 1.0 - std::exp(-t / tau), 1e-14);
  }
}

}  // namespace
}  // namespace strnav::opt
