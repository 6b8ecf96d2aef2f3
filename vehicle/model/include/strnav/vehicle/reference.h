// SE(2) reference trajectories, the one timed reference type of strnav: what the
// planner makes (planning::MakeReference, Eq. 7) and the tracking controllers follow.
// The B3 lemniscate and square (docs/benchmarks.md), a circle, and any reference
// read from CSV (`t,x,y,yaw,v,omega`, WriteReferenceCsv).
//
// A reference is a list of samples at increasing times. Between samples it is
// interpolated linearly (yaw unwrapped, so no +-pi jump can reach a cost); after the
// last sample it holds the last pose with zero speed. The reference input u_ref =
// (v, omega) is that of the samples (for generated references: omega = dyaw/dt over
// each interval, so that T_ref,k+1 = T_ref,k Exp(dt u_ref,k) holds on straight and
// turning stretches, and a sharp corner turns within one interval).
#pragma once

#include <string>
#include <vector>

namespace strnav::vehicle {

struct ReferenceState {
  double t_s = 0.0;
  double x_m = 0.0, y_m = 0.0;
  double yaw_rad = 0.0;  ///< unwrapped (continuous along the trajectory)
  double v_mps = 0.0, omega_radps = 0.0;
  double s_m = 0.0;  ///< arc length from the start
  /// Body-frame lateral velocity of the reference (0 unless a controller models tyre
  /// slip, see ControllerConfig::slip_coefficient_s2pm).
  double vy_mps = 0.0;
  double curvature_inv_m = 0.0;  ///< of the path (planning::MakeReference sets it)
};

/// Where a point projects onto the reference path.
struct PathProjection {
  double distance_m = 0.0;  ///< Euclidean distance to the path (the cross-track error)
  double s_m = 0.0;         ///< arc length of the foot point
  double t_s = 0.0;         ///< time of the foot point (linear within the segment)
  double yaw_rad = 0.0;     ///< path heading at the foot point (the segment's)
  int segment = 0;          ///< index i of the segment [i, i+1]
};

class ReferenceTrajectory {
 public:
  ReferenceTrajectory() = default;
  /// Samples must have strictly increasing t_s and finite values; throws
  /// std::invalid_argument naming the sample otherwise. Unwraps yaw and fills s_m.
  explicit ReferenceTrajectory(std::vector<ReferenceState> samples, std::string name = "");

  const std::string& name() const { return name_; }
  const std::vector<ReferenceState>& samples() const { return samples_; }
  bool empty() const { return samples_.empty(); }
  double start_time_s() const { return samples_.front().t_s; }
  double end_time_s() const { return samples_.back().t_s; }
  double length_m() const { return samples_.back().s_m; }

  /// The state at time t (interpolated; before the start: the first sample; after
  /// the end: the last pose, v = omega = 0).
  ReferenceState At(double t_s) const;

  /// Nearest point of the path polyline to (x, y). With `hint_segment` >= 0 only the
  /// segments in [hint - window_back, hint + window_ahead] are searched (local search
  /// for the controllers' spatial re-indexing, which also keeps a self-crossing path
  /// such as the lemniscate from jumping branches); otherwise all of them.
  PathProjection Project(double x_m, double y_m, int hint_segment = -1, int window_back = 5,
                         int window_ahead = 60) const;

 private:
  std::vector<ReferenceState> samples_;
  std::string name_;
};

/// Lemniscate of Gerono x = A sin s, y = A sin s cos s, one loop from the origin,
/// traversed at constant speed (arc-length parameterized), sampled every dt_s.
ReferenceTrajectory MakeLemniscate(double speed_mps, double dt_s, double a_m = 8.0);

/// Square of the given side with sharp corners, one loop counter-clockwise from
/// (0, 0) heading +x, constant speed.
ReferenceTrajectory MakeSquare(double speed_mps, double dt_s, double side_m = 10.0);

/// Circle of the given radius, one loop counter-clockwise from (0, 0) heading +x.
ReferenceTrajectory MakeCircle(double speed_mps, double dt_s, double radius_m = 3.0);

/// Reads `t,x,y,yaw,v,omega` (header line required; s, m, m, rad, m/s, rad/s). Throws
/// std::runtime_error naming the file and line for a missing file, a bad header, a
/// malformed or non-finite value, a value beyond its range (|t|, |x|, |y|, |yaw| <= 1e6,
/// |v| <= 100 m/s, |omega| <= 100 rad/s), times that do not increase, or samples that
/// span more than a day (86400 s).
ReferenceTrajectory LoadReferenceCsv(const std::string& path);

/// Writes `t,x,y,yaw,v,omega` (what LoadReferenceCsv reads), atomically; throws
/// std::runtime_error naming the path when it cannot.
void WriteReferenceCsv(const std::string& path, const ReferenceTrajectory& reference);

/// By name: "lemniscate", "square", "circle"; anything else is read as a CSV file.
ReferenceTrajectory MakeReference(const std::string& name_or_file, double speed_mps, double dt_s);

}  // namespace strnav::vehicle
