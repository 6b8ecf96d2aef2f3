// Summary statistics of the benchmark commands.
#pragma once

#include <algorithm>
#include <cmath>
#include <vector>

namespace strnav::app {

/// The q-quantile (0..1) with linear interpolation; NaN for no data. q = 0.5 is the median.
inline double Percentile(std::vector<double> v, double q) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const double pos = q * (v.size() - 1);
  const size_t lo = static_cast<size_t>(std::floor(pos));
  const size_t hi = std::min(v.size() - 1, lo + 1);
  return v[lo] + (pos - lo) * (v[hi] - v[lo]);
}

inline double Mean(const std::vector<double>& v) {
  if (v.empty()) return std::nan("");
  double s = 0.0;
  for (double x : v) s += x;
  return s / v.size();
}

}  // namespace strnav::app
