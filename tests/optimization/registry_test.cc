#include <gtest/gtest.h>

#include "strnav/optimization/solver_registry.h"

namespace strnav::opt {
namespace {

// A user's own backend: solves only unconstrained diagonal QPs, to show that the
// registry takes any QpSolver.
class DiagonalQp final : public QpSolver {
 public:
  std::string Name() const override { return "diagonal"; }
  Error Solve(const QpProblem& p, const QpOptions& o, QpSolution* s) override {
    if (Error e = Validate(p, o); !e.ok()) return e;
    s->z = -p.g.cwiseQuotient(p.H.diagonal());
    s->y_a.setZero(p.num_rows());
    s->y_x.setZero(p.num_variables());
    s->summary = {};
    s->summary.backend = Name();
    s->summary.status = SolveStatus::kSolved;
    return Error::Ok();
  }
};

TEST(Registry, BuiltinsAreThere) {
  const auto qp = QpSolverNames();
  EXPECT_NE(std::find(qp.begin(), qp.end(), "active_set"), qp.end());
  EXPECT_NE(std::find(qp.begin(), qp.end(), "ipopt"), qp.end());
  const auto nlp = NlpSolverNames();
  EXPECT_NE(std::find(nlp.begin(), nlp.end(), "ipopt"), nlp.end());
  EXPECT_NE(std::find(nlp.begin(), nlp.end(), "nlopt"), nlp.end());
  Error e;
  auto s = CreateQpSolver("active_set", &e);
  ASSERT_NE(s, nullptr);
  EXPECT_TRUE(e.ok());
  EXPECT_EQ(s->Name(), "active_set");
  EXPECT_EQ(CreateNlpSolver("nlopt")->Name(), "nlopt");
}

TEST(Registry, UnknownNameListsTheKnownOnes) {
  Error e;
  EXPECT_EQ(CreateQpSolver("osqp", &e), nullptr);
  EXPECT_EQ(e.code, ErrorCode::kUnknownBackend);
  EXPECT_NE(e.message.find("osqp"), std::string::npos);
  EXPECT_NE(e.message.find("active_set"), std::string::npos);
  EXPECT_EQ(CreateNlpSolver("", &e), nullptr);
  EXPECT_EQ(e.code, ErrorCode::kUnknownBackend);
}

TEST(Registry, UserBackendIsSelectableByName) {
  ASSERT_TRUE(RegisterQpSolver("diagonal", [] { return std::make_unique<DiagonalQp>(); }).ok());
  // Taken names are refused unless replaced explicitly.
  EXPECT_EQ(RegisterQpSolver("diagonal", [] { return std::make_unique<DiagonalQp>(); }).code,
            ErrorCode::kInvalidOption);
  EXPECT_TRUE(RegisterQpSolver(
                  "diagonal", [] { return std::make_unique<DiagonalQp>(); }, true)
                  .ok());
  EXPECT_EQ(RegisterQpSolver("", [] { return std::make_unique<DiagonalQp>(); }).code,
            ErrorCode::kInvalidOption);
  EXPECT_EQ(RegisterQpSolver("empty", nullptr).code, ErrorCode::kInvalidOption);

  auto solver = CreateQpSolver("diagonal");
  ASSERT_NE(solver, nullptr);
  QpProblem p;
  p.H = Eigen::Vector2d(2, 4).asDiagonal();
  p.g = Eigen::Vector2d(-2, 8);
  p.A.resize(0, 2);
  QpSolution s;
  ASSERT_TRUE(solver->Solve(p, {}, &s).ok());
  EXPECT_DOUBLE_EQ(s.z[0], 1.0);
  EXPECT_DOUBLE_EQ(s.z[1], -2.0);
}

}  // namespace
}  // namespace strnav::opt
