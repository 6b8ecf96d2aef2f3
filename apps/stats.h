// Summary statistics of the benchmark commands.
#pragma once

#include <algorithm>
#include <cmath>
#include <vector>

#include "strnav/common/stats.h"

namespace strnav::app {

inline double Mean(const std::vector<double>& v) {
  if (v.empty()) return std::nan("");
  double s = 0.0;
  for (double x : v) s += x;
  return s / v.size();
}

}  // namespace strnav::app
