// Summary statistics of the benchmark commands.
#pragma once

#include <algorithm>
#include <cmath>
#include <vector>

#include "strnav/optimization/stats.h"

namespace strnav::app {

/// The q-quantile (0..1) with linear interpolation; NaN for no data. q = 0.5 is the median.
using opt::Percentile;

inline double Mean(const std::vector<double>& v) {
  if (v.empty()) return std::nan("");
  double s = 0.0;
  for (double x : v) s += x;
  return s / v.size();
}

}  // namespace strnav::app
