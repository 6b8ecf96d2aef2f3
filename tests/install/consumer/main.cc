// An outside project using the installed strnav::optimization.
#include <cstdio>

#include <strnav/optimization/se2.h>
#include <strnav/optimization/solver_registry.h>

int main() {
  // min (z0 - 2)^2 + (z1 + 3)^2, z0 <= 1, z1 >= -1  ->  z = (1, -1)
  strnav::opt::QpProblem p;
  p.H = Eigen::Matrix2d::Identity() * 2.0;
  p.g = Eigen::Vector2d(-4, 6);
  p.A.resize(0, 2);
  const double inf = std::numeric_limits<double>::infinity();
  p.lower_x = Eigen::Vector2d(-inf, -1);
  p.upper_x = Eigen::Vector2d(1, inf);
  auto solver = strnav::opt::CreateQpSolver("active_set");
  strnav::opt::QpSolution s;
  if (!solver || !solver->Solve(p, {}, &s).ok()) return 1;
  const auto T = strnav::opt::SE2::Exp(Eigen::Vector3d(0.1, 0.2, 0.3));
  std::printf("%s z = (%g, %g), |Log(Exp(xi))| = %.3f\n", strnav::opt::ToString(s.summary.status),
              s.z[0], s.z[1], T.Log().norm());
  return s.summary.status == strnav::opt::SolveStatus::kSolved ? 0 : 1;
}
