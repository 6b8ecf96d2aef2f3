// Arc-length helpers on 2D polylines (paths as lists of points), shared by the
// smoother, the local avoidance and the mission runner.
#pragma once

#include <vector>

#include <Eigen/Core>

namespace strnav::planning {

/// Cumulative arc length at each vertex (0 at the first); empty for an empty path.
std::vector<double> ArcLengths(const std::vector<Eigen::Vector2d>& path_m);

/// Total length (0 for fewer than two points).
double PolylineLength(const std::vector<Eigen::Vector2d>& path_m);

/// Arc length of the point of the polyline nearest to p (the first one on a tie; 0
/// for fewer than two points).
double ProjectArcLength(const std::vector<Eigen::Vector2d>& path_m, const Eigen::Vector2d& p);

/// The same, searching only the segments that overlap [s_hint - back, s_hint + ahead]
/// (s_hint clamped to [0, length]): a point followed along a path that passes near
/// itself (a hairpin, a loop) stays on its stretch instead of jumping to another.
double ProjectArcLength(const std::vector<Eigen::Vector2d>& path_m, const Eigen::Vector2d& p,
                        double s_hint_m, double back_m, double ahead_m);

/// The point at arc length s (clamped to [0, length]); path must not be empty. No
/// copy of the path (the crawl's pure-pursuit target each tick).
Eigen::Vector2d PointAtArcLength(const std::vector<Eigen::Vector2d>& path_m, double s_m);

/// The part of the polyline from arc length s0 on (clamped to [0, length]), starting
/// at the point at s0 itself. A result shorter than two distinct points (s0 at or
/// beyond the end) is the last point preceded by a point 1 mm before it in -x, so
/// that callers always get a direction.
std::vector<Eigen::Vector2d> PolylineFrom(const std::vector<Eigen::Vector2d>& path_m, double s0_m);

/// The part of the polyline up to arc length s1 (clamped to [0, length]), ending at
/// the point at s1 itself; the whole path when s1 >= its length. At least the first
/// point (empty for an empty path).
std::vector<Eigen::Vector2d> PolylineUpTo(const std::vector<Eigen::Vector2d>& path_m, double s1_m);

}  // namespace strnav::planning
