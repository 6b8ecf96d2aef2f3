// Errors and outcomes shared by every strnav solver backend.
//
// Following OSQP's convention, an *error* (an invalid problem or option, an unknown
// backend) is kept apart from an *outcome* (the status of a solve that ran). A
// function that can fail on its input returns `Error`; `Error::ok()` is true when it
// did not fail. A solve that ran reports a `SolveStatus` in its summary.
#pragma once

#include <string>

namespace strnav::opt {

/// What kind of invalid input an `Error` reports.
enum class ErrorCode {
  kOk = 0,
  kDimensionMismatch,  ///< sizes of the problem's vectors/matrices disagree
  kNonFinite,          ///< a NaN (or an infinity where none is allowed)
  kInvalidBounds,      ///< a lower bound above its upper bound
  kNotSymmetric,       ///< the Hessian H is not symmetric
  kInvalidOption,      ///< an option out of its range, or unknown to the backend
  kMissingFunction,    ///< an NLP callback that must be set is empty
  kInvalidStructure,   ///< a sparsity index out of range or in the wrong triangle
  kUnknownBackend,     ///< no backend registered under the requested name
  kBackendFailure,     ///< the third-party backend could not be set up
};

/// An error with a code and a message that names the offending field and value,
/// e.g. `lower_a[3] = 2 > upper_a[3] = 1`. Default-constructed: no error.
struct Error {
  ErrorCode code = ErrorCode::kOk;
  std::string message;

  bool ok() const { return code == ErrorCode::kOk; }
  static Error Ok() { return {}; }
};

/// Outcome of a solve that ran.
enum class SolveStatus {
  kSolved = 0,       ///< optimal within the tolerances
  kMaxIterations,    ///< stopped at Options::max_iterations
  kTimeLimit,        ///< stopped at Options::time_limit_s
  kInfeasible,       ///< the constraints admit no point (proven, for the active-set QP)
  kNonConvex,        ///< the solver needs a positive definite H and H is not
  kEvaluationError,  ///< a user callback returned false or produced NaN
  kNumericalError,   ///< the backend stopped on numerical trouble
  kNotSolved,        ///< no solve has run yet
};

/// "solved", "max_iterations", ... (stable names used in JSON output).
const char* ToString(SolveStatus status);
const char* ToString(ErrorCode code);

}  // namespace strnav::opt
