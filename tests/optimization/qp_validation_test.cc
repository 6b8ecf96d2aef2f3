// Every invalid QP field and option gives its own error naming the field.
#include <gtest/gtest.h>

#include "qp_test_util.h"
#include "strnav/optimization/active_set_qp.h"
#include "strnav/optimization/ipopt_backend.h"

namespace strnav::opt {
namespace {

using testing::AddRow;
using testing::Diagonal;
using testing::kInf;

QpProblem Good() {
  QpProblem p = Diagonal(Eigen::Vector3d(1, 2, 3), Eigen::Vector3d(1, 1, 1));
  AddRow(&p, {1, 1, 1}, -1, 1);
  p.lower_x = Eigen::Vector3d::Constant(-5);
  p.upper_x = Eigen::Vector3d::Constant(5);
  return p;
}

void ExpectError(const QpProblem& p, const QpOptions& o, ErrorCode code, const std::string& field) {
  const Error e = Validate(p, o);
  EXPECT_EQ(e.code, code) << e.message;
  EXPECT_NE(e.message.find(field), std::string::npos)
      << "'" << e.message << "' should name " << field;
  // Both backends refuse it the same way, and leave the solution untouched.
  ActiveSetQpSolver as;
  IpoptQpSolver ip;
  for (QpSolver* s : {static_cast<QpSolver*>(&as), static_cast<QpSolver*>(&ip)}) {
    QpSolution sol;
    sol.summary.iterations = -7;
    EXPECT_EQ(s->Solve(p, o, &sol).code, code) << s->Name();
    EXPECT_EQ(sol.summary.iterations, -7) << s->Name();
  }
}

TEST(QpValidation, GoodProblemPasses) { EXPECT_TRUE(Validate(Good()).ok()); }

TEST(QpValidation, EmptyProblem) {
  QpProblem p;
  ExpectError(p, {}, ErrorCode::kDimensionMismatch, "g");
}

TEST(QpValidation, HessianSize) {
  QpProblem p = Good();
  p.H = Eigen::MatrixXd::Identity(2, 2);
  ExpectError(p, {}, ErrorCode::kDimensionMismatch, "H");
}

TEST(QpValidation, ConstraintColumns) {
  QpProblem p = Good();
  p.A = Eigen::MatrixXd::Ones(1, 2);
  ExpectError(p, {}, ErrorCode::kDimensionMismatch, "A");
}

TEST(QpValidation, RowBoundSizes) {
  QpProblem p = Good();
  p.lower_a = Eigen::Vector2d(0, 0);
  ExpectError(p, {}, ErrorCode::kDimensionMismatch, "lower_a");
  p = Good();
  p.upper_a.resize(0);
  ExpectError(p, {}, ErrorCode::kDimensionMismatch, "upper_a");
}

TEST(QpValidation, VariableBoundSizes) {
  QpProblem p = Good();
  p.lower_x = Eigen::Vector2d(0, 0);
  ExpectError(p, {}, ErrorCode::kDimensionMismatch, "lower_x");
  p = Good();
  p.upper_x.resize(0);  // one given, the other empty
  ExpectError(p, {}, ErrorCode::kDimensionMismatch, "upper_x");
}

TEST(QpValidation, NonFiniteEntries) {
  QpProblem p = Good();
  p.H(1, 1) = std::nan("");
  ExpectError(p, {}, ErrorCode::kNonFinite, "H(1, 1)");
  p = Good();
  p.g[2] = kInf;
  ExpectError(p, {}, ErrorCode::kNonFinite, "g[2]");
  p = Good();
  p.A(0, 1) = std::nan("");
  ExpectError(p, {}, ErrorCode::kNonFinite, "A(0, 1)");
  p = Good();
  p.lower_a[0] = std::nan("");
  ExpectError(p, {}, ErrorCode::kNonFinite, "lower_a[0]");
  p = Good();
  p.upper_x[1] = -kInf;
  ExpectError(p, {}, ErrorCode::kNonFinite, "upper_x[1]");
}

TEST(QpValidation, LowerAboveUpper) {
  QpProblem p = Good();
  p.lower_a[0] = 2;
  ExpectError(p, {}, ErrorCode::kInvalidBounds, "lower_a[0] = 2 > upper_a[0] = 1");
  p = Good();
  p.lower_x[2] = 6;
  ExpectError(p, {}, ErrorCode::kInvalidBounds, "lower_x[2]");
}

TEST(QpValidation, HessianNotSymmetric) {
  QpProblem p = Good();
  p.H(0, 2) = 0.5;
  ExpectError(p, {}, ErrorCode::kNotSymmetric, "H(2, 0)");
}

TEST(QpValidation, EachInvalidOption) {
  const QpProblem p = Good();
  QpOptions o;
  o.max_iterations = 0;
  ExpectError(p, o, ErrorCode::kInvalidOption, "max_iterations");
  o = {};
  o.time_limit_s = 0;
  ExpectError(p, o, ErrorCode::kInvalidOption, "time_limit_s");
  o = {};
  o.time_limit_s = std::nan("");
  ExpectError(p, o, ErrorCode::kInvalidOption, "time_limit_s");
  o = {};
  o.feasibility_tol = -1;
  ExpectError(p, o, ErrorCode::kInvalidOption, "feasibility_tol");
  o = {};
  o.symmetry_tol = 0;
  ExpectError(p, o, ErrorCode::kInvalidOption, "symmetry_tol");
  o = {};
  o.backend_options = {{"", 1}};
  ExpectError(p, o, ErrorCode::kInvalidOption, "backend_options");
}

}  // namespace
}  // namespace strnav::opt
