// Helpers shared by the QP test files.
#pragma once

#include <limits>

#include <gtest/gtest.h>

#include "strnav/optimization/qp_problem.h"

namespace strnav::opt::testing {

constexpr double kInf = std::numeric_limits<double>::infinity();

// min 0.5 z'Hz + g'z with H diagonal, no rows.
inline QpProblem Diagonal(const Eigen::VectorXd& h, const Eigen::VectorXd& g) {
  QpProblem p;
  p.H = h.asDiagonal();
  p.g = g;
  p.A.resize(0, g.size());
  p.lower_a.resize(0);
  p.upper_a.resize(0);
  return p;
}

inline void AddRow(QpProblem* p, std::initializer_list<double> a, double lo, double hi) {
  const Eigen::Index m = p->A.rows(), n = p->g.size();
  p->A.conservativeResize(m + 1, n);
  Eigen::Index j = 0;
  for (double v : a) p->A(m, j++) = v;
  p->lower_a.conservativeResize(m + 1);
  p->upper_a.conservativeResize(m + 1);
  p->lower_a[m] = lo;
  p->upper_a[m] = hi;
}

}  // namespace strnav::opt::testing
