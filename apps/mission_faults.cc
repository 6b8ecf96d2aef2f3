#include "mission_faults.h"

#include <cmath>
#include <memory>

#include <fmt/format.h>

#include "output.h"
#include "strnav/optimization/fault_injection_qp.h"
#include "strnav/optimization/solver_registry.h"

namespace strnav::app {

const char* FaultName(FaultKind kind) {
  switch (kind) {
    case FaultKind::kLidarDropout:
      return "lidar_dropout";
    case FaultKind::kOdometryFreeze:
      return "odometry_freeze";
    case FaultKind::kImuSpike:
      return "imu_spike";
    case FaultKind::kKidnap:
      return "kidnap";
    case FaultKind::kBlockedGoal:
      return "blocked_goal";
    case FaultKind::kSolverFailure:
      return "solver_failure";
  }
  return "?";
}

Fault ParseFault(const std::string& spec) {
  const size_t at = spec.find('@');
  auto bad = [&](const std::string& why) {
    return InputError(
        fmt::format("--fault '{}': {} (expected NAME@T[:D], NAME one of "
                    "lidar_dropout, odometry_freeze, imu_spike, kidnap, "
                    "blocked_goal, solver_failure)",
                    spec, why));
  };
  if (at == std::string::npos) throw bad("no '@'");
  const std::string name = spec.substr(0, at), rest = spec.substr(at + 1);
  Fault f;
  bool found = false;
  for (FaultKind k : {FaultKind::kLidarDropout, FaultKind::kOdometryFreeze, FaultKind::kImuSpike,
                      FaultKind::kKidnap, FaultKind::kBlockedGoal, FaultKind::kSolverFailure}) {
    if (name == FaultName(k)) {
      f.kind = k;
      found = true;
    }
  }
  if (!found) throw bad("unknown fault '" + name + "'");
  auto number = [&](const std::string& text, const char* what) {
    size_t used = 0;
    double v = 0.0;
    try {
      v = std::stod(text, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != text.size() || !std::isfinite(v) || v < 0.0)
      throw bad(fmt::format("{} '{}' is not a non-negative number", what, text));
    return v;
  };
  const size_t colon = rest.find(':');
  const std::string first = rest.substr(0, colon);
  if (f.kind == FaultKind::kBlockedGoal) {
    if (colon != std::string::npos) throw bad("blocked_goal takes no duration");
    const double k = number(first, "goal number");
    if (k < 1 || k != std::floor(k)) throw bad("the goal number must be an integer >= 1");
    f.goal = static_cast<int>(k);
    return f;
  }
  f.t_s = number(first, "time");
  const bool lasting = f.kind == FaultKind::kLidarDropout || f.kind == FaultKind::kOdometryFreeze ||
                       f.kind == FaultKind::kSolverFailure;
  if (lasting) {
    if (colon == std::string::npos) throw bad("this fault needs a duration ':D'");
    f.duration_s = number(rest.substr(colon + 1), "duration");
    if (!(f.duration_s > 0.0)) throw bad("the duration must be > 0");
  } else if (colon != std::string::npos) {
    throw bad("this fault takes no duration");
  }
  return f;
}

bool& QpFailureSwitch() {
  static bool failing = false;
  return failing;
}

void RegisterFaultInjectionQp() {
  static const bool registered = [] {
    opt::RegisterQpSolver(
        "fault_injection",
        [] { return std::make_unique<opt::FaultInjectionQpSolver>(&QpFailureSwitch()); }, true);
    return true;
  }();
  (void)registered;
}

}  // namespace strnav::app
