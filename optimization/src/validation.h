// Field checks shared by the QP and NLP validators (internal).
#pragma once

#include <Eigen/Core>

#include "strnav/optimization/status.h"

namespace strnav::opt {

/// NaN never, lower may be -inf, upper +inf, lower <= upper; names the entry.
Error CheckBounds(const Eigen::VectorXd& lo, const Eigen::VectorXd& hi, const char* lo_name,
                  const char* hi_name);
/// `name` has size `expected` ("what" says why).
Error CheckSize(Eigen::Index actual, Eigen::Index expected, const char* name, const char* what);

}  // namespace strnav::opt
