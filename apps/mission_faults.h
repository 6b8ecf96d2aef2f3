// Faults injected into a simulated mission (`strnav demo --fault ...`), to test that
// the stack survives them: each is "NAME@T[:D]" (at T seconds of simulated time, for
// D seconds where it lasts), except blocked_goal@K (goal number K, from 1):
//   lidar_dropout@T:D    no LiDAR scans reach the localizer
//   odometry_freeze@T:D  the wheel encoders read zero (stuck)
//   imu_spike@T          one gyro sample of 20 rad/s
//   kidnap@T             the robot is carried 1 m to its left (the odometry sees nothing)
//   blocked_goal@K       an obstacle (1 m across) stands on goal K from the start
//   solver_failure@T:D   the controller's QP solver fails every solve
#pragma once

#include <string>
#include <vector>

namespace strnav::app {

enum class FaultKind {
  kLidarDropout,
  kOdometryFreeze,
  kImuSpike,
  kKidnap,
  kBlockedGoal,
  kSolverFailure
};

struct Fault {
  FaultKind kind = FaultKind::kLidarDropout;
  double t_s = 0.0;
  double duration_s = 0.0;
  int goal = 0;  ///< blocked_goal: the goal number (from 1)
  /// True during [t_s, t_s + duration_s) (time-windowed faults).
  bool Active(double t) const { return t >= t_s && t < t_s + duration_s; }
};

const char* FaultName(FaultKind kind);
/// Parses "NAME@T[:D]"; throws InputError naming the spec and what is wrong.
Fault ParseFault(const std::string& spec);

/// Registers the QP backend "fault_injection" (opt::FaultInjectionQpSolver): the
/// active-set solver, except that every solve fails (status kNumericalError) while
/// QpFailureSwitch() is true. Registers once.
void RegisterFaultInjectionQp();
bool& QpFailureSwitch();

}  // namespace strnav::app
