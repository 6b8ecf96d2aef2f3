// Output helpers of the CLI: files are written atomically (temporary name, then
// rename), so an error never leaves a half-written result.
#pragma once

#include <stdexcept>
#include <string>

#include <nlohmann/json.hpp>

#include "strnav/common/atomic_file.h"

namespace strnav::app {

/// A bad command-line input: the CLI prints it and exits with code 2.
struct InputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// Runs f(), turning std::invalid_argument and std::runtime_error (bad files, bad
/// values, named by the loaders) into InputError (exit 2).
template <typename F>
auto AsInputError(F&& f) -> decltype(f()) {
  try {
    return f();
  } catch (const std::invalid_argument& e) {
    throw InputError(e.what());
  } catch (const std::runtime_error& e) {
    throw InputError(e.what());
  }
}

/// A shipped file (configs, maps) in the source tree, e.g. "data/configs/vehicle.yaml".
/// The shared data folder: `given` if not empty, else $STRNAV_DATA_DIR, else
/// ../shared/data next to the source tree. Throws InputError (naming `option`) when it
/// is not a directory.
std::string SharedDataDir(const std::string& given, const std::string& option = "--data");

inline std::string SourceFile(const std::string& relative) {
  return std::string(STRNAV_SOURCE_DIR) + "/" + relative;
}

using strnav::WriteFileAtomic;  // strnav/common/atomic_file.h
void WriteJsonAtomic(const std::string& path, const nlohmann::json& j);

/// A --threads value: `threads` when > 0, else the machine's hardware threads (at least 1).
int ThreadsOrCores(int threads);

}  // namespace strnav::app
