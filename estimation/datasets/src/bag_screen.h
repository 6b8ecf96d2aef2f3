// The checks the bag runs (EKF, LIO, localizer) make of each message before they use it:
// its header stamp against the bag's record time and its values against physical ranges.
// Each run documents what it does with a message that fails: left out and counted
// (Skipped), or an error naming it.
#pragma once

#include <cmath>
#include <cstdio>
#include <limits>
#include <string>

#include "strnav/common/params.h"
#include "strnav/estimation/ekf.h"

namespace strnav::estimation::screen {

/// Messages left out, and the first of them ("topic #index: why").
struct Skipped {
  long count = 0;
  std::string first;
  void Add(const std::string& topic, size_t index, const std::string& why) {
    if (count++ == 0) first = topic + " #" + std::to_string(index) + ": " + why;
  }
};

/// "" when a header stamp lies within kMaxStampSkew_s of the message's record time (a
/// clock glitch, a zero or random stamp do not), else why not.
inline std::string Stamp(double stamp_s, double record_s) {
  if (std::isfinite(stamp_s) && std::abs(stamp_s - record_s) <= kMaxStampSkew_s) return "";
  return "stamp " + std::to_string(stamp_s) + " s, recorded at " + std::to_string(record_s) +
         " s (more than " + params::Shortest(kMaxStampSkew_s) + " s apart)";
}

/// "" when |value| <= limit (and finite), else "what is not finite" or "what V unit (at
/// most L unit)".
inline std::string Within(const char* what, double value, double limit, const char* unit) {
  if (std::abs(value) <= limit) return "";
  if (!std::isfinite(value)) return std::string(what) + " is not finite";
  auto g = [](double v) {  // 6 digits: values often come from float fields
    char b[32];
    std::snprintf(b, sizeof b, "%.6g", v);
    return std::string(b);
  };
  return std::string(what) + " " + g(value) + " " + unit + " (at most " + g(limit) + " " + unit +
         ")";
}

/// The largest |entry| of v, NaN when one is NaN (Eigen's maxCoeff may pass over a NaN).
template <typename V>
double Largest(const V& v) {
  return v.allFinite() ? v.cwiseAbs().maxCoeff() : std::numeric_limits<double>::quiet_NaN();
}

/// The physical ranges of message values the runs accept.
inline constexpr double kMaxRate_radps = 100.0;           ///< a gyro's, an odometry's yaw rate
inline constexpr double kMaxSpecificForce_mps2 = 1000.0;  ///< an accelerometer's (100 g)
inline constexpr double kMaxSpeed_mps = 100.0;            ///< an odometry's
inline constexpr double kMaxPosition_m = 1e7;             ///< a pose's coordinate
inline constexpr double kMaxPointTime_s = 1.0;            ///< a point's time from its cloud's stamp

}  // namespace strnav::estimation::screen
