#include "strnav/planning/polyline.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace strnav::planning {

std::vector<double> ArcLengths(const std::vector<Eigen::Vector2d>& p) {
  std::vector<double> s(p.size(), 0.0);
  for (size_t i = 1; i < p.size(); ++i) s[i] = s[i - 1] + (p[i] - p[i - 1]).norm();
  return s;
}

double PolylineLength(const std::vector<Eigen::Vector2d>& p) {
  return p.empty() ? 0.0 : ArcLengths(p).back();
}

double ProjectArcLength(const std::vector<Eigen::Vector2d>& path, const Eigen::Vector2d& p) {
  const double inf = std::numeric_limits<double>::infinity();
  return ProjectArcLength(path, p, 0.0, inf, inf);
}

double ProjectArcLength(const std::vector<Eigen::Vector2d>& path, const Eigen::Vector2d& p,
                        double s_hint, double back, double ahead) {
  s_hint = std::clamp(s_hint, 0.0, PolylineLength(path));
  const double lo = s_hint - back, hi = s_hint + ahead;
  double best = std::numeric_limits<double>::infinity(), s_best = 0.0, s = 0.0;
  for (size_t i = 0; i + 1 < path.size() && s <= hi; ++i) {
    const Eigen::Vector2d d = path[i + 1] - path[i];
    const double len2 = d.squaredNorm(), len = std::sqrt(len2);
    if (s + len >= lo) {
      const double w = len2 > 0 ? std::clamp((p - path[i]).dot(d) / len2, 0.0, 1.0) : 0.0;
      const double dist = (path[i] + w * d - p).norm();
      if (dist < best) {
        best = dist;
        s_best = s + w * len;
      }
    }
    s += len;
  }
  return s_best;
}

Eigen::Vector2d PointAtArcLength(const std::vector<Eigen::Vector2d>& path, double s_at) {
  double s = 0.0;
  for (size_t i = 0; i + 1 < path.size(); ++i) {
    const double len = (path[i + 1] - path[i]).norm();
    if (s + len >= s_at) {
      const double w = len > 0 ? std::clamp((s_at - s) / len, 0.0, 1.0) : 0.0;
      return path[i] + w * (path[i + 1] - path[i]);
    }
    s += len;
  }
  return path.back();
}

std::vector<Eigen::Vector2d> PolylineFrom(const std::vector<Eigen::Vector2d>& path, double s0) {
  std::vector<Eigen::Vector2d> out;
  double s = 0.0;
  for (size_t i = 0; i + 1 < path.size(); ++i) {
    const double len = (path[i + 1] - path[i]).norm();
    if (out.empty() && s + len >= s0) {
      const double w = len > 0 ? std::clamp((s0 - s) / len, 0.0, 1.0) : 0.0;
      out.push_back(path[i] + w * (path[i + 1] - path[i]));
    }
    if (!out.empty() && (path[i + 1] - out.back()).norm() > 1e-6) out.push_back(path[i + 1]);
    s += len;
  }
  if (out.size() < 2 && !path.empty()) {
    out = {path.back() - 1e-3 * Eigen::Vector2d::UnitX(), path.back()};
  }
  return out;
}

std::vector<Eigen::Vector2d> PolylineUpTo(const std::vector<Eigen::Vector2d>& path, double s1) {
  std::vector<Eigen::Vector2d> out;
  if (path.empty()) return out;
  out.push_back(path.front());
  double s = 0.0;
  for (size_t i = 0; i + 1 < path.size(); ++i) {
    const double len = (path[i + 1] - path[i]).norm();
    if (s + len >= s1) {
      const double w = len > 0 ? std::clamp((s1 - s) / len, 0.0, 1.0) : 0.0;
      const Eigen::Vector2d end = path[i] + w * (path[i + 1] - path[i]);
      if ((end - out.back()).norm() > 1e-9) out.push_back(end);
      return out;
    }
    out.push_back(path[i + 1]);
    s += len;
  }
  return out;
}

}  // namespace strnav::planning
