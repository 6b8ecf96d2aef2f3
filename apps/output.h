// Output helpers of the CLI: files are written atomically (temporary name, then
// rename), so an error never leaves a half-written result.
#pragma once

#include <stdexcept>
#include <string>

#include <nlohmann/json.hpp>

namespace strnav::app {

/// A bad command-line input: the CLI prints it and exits with code 2.
struct InputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// Writes `content` to `path` via `path.tmp` + rename; creates parent folders.
/// Throws std::runtime_error naming the path.
void WriteFileAtomic(const std::string& path, const std::string& content);
void WriteJsonAtomic(const std::string& path, const nlohmann::json& j);

}  // namespace strnav::app
