// Summary statistics shared by the closed loop's metrics (vehicle/) and the benchmark
// commands (apps/).
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace strnav {

/// The q-quantile (q in [0, 1]) with linear interpolation between the order
/// statistics at q (n - 1); q = 0.5 is the median. `if_empty` for no data.
inline double Percentile(std::vector<double> v, double q,
                         double if_empty = std::numeric_limits<double>::quiet_NaN()) {
  if (v.empty()) return if_empty;
  std::sort(v.begin(), v.end());
  const double pos = q * (v.size() - 1);
  const size_t lo = static_cast<size_t>(std::floor(pos));
  const size_t hi = std::min(v.size() - 1, lo + 1);
  return v[lo] + (pos - lo) * (v[hi] - v[lo]);
}

}  // namespace strnav
