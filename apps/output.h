// Output helpers of the CLI: files are written atomically (temporary name, then
// rename), so an error never leaves a half-written result.
#pragma once

#include <stdexcept>
#include <string>

#include <nlohmann/json.hpp>

#include "strnav/optimization/atomic_file.h"

namespace strnav::app {

/// A bad command-line input: the CLI prints it and exits with code 2.
struct InputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

using strnav::WriteFileAtomic;  // strnav/optimization/atomic_file.h
void WriteJsonAtomic(const std::string& path, const nlohmann::json& j);

}  // namespace strnav::app
