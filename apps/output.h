// Output helpers of the CLI: files are written atomically (temporary name, then
// rename), so an error never leaves a half-written result.
#pragma once

#include <stdexcept>
#include <string>

#include <CLI/CLI.hpp>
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

/// strnav's data folder (configs, maps, scenarios and the public datasets; data/ of the
/// source tree): $STRNAV_DATA_DIR when set, else share/strnav beside the prefix of the
/// running executable (PREFIX/bin/strnav -> PREFIX/share/strnav; in a build tree
/// BUILD/share/strnav links to the source's data/). Found at run time: no path is
/// compiled in.
const std::string& DataDir();
/// A file of the data folder, e.g. DataFile("configs/vehicle.yaml").
std::string DataFile(const std::string& relative);
/// The datasets folder of a --data option: `given` if not empty, else DataDir(). Throws
/// InputError (naming `option`) when it is not a directory.
std::string SharedDataDir(const std::string& given, const std::string& option = "--data");

/// Makes the output folder `dir` of an option (an existing folder is fine). Its parent
/// must exist: a mistyped path does not grow a tree of folders somewhere. Throws
/// InputError naming `option` when the parent is missing or `dir` is not a folder.
void MakeOutputDir(const std::string& dir, const std::string& option = "--out");

using strnav::WriteFileAtomic;  // strnav/common/atomic_file.h
void WriteJsonAtomic(const std::string& path, const nlohmann::json& j);

/// A CLI check for a number option: a finite decimal number within [lo, hi] (`unit` is
/// shown with the range); NaN, infinity, hexadecimal and out-of-range values are refused
/// naming the range.
CLI::Validator Within(double lo, double hi, const std::string& unit);

/// A CLI check for a seed: decimal digits only (no sign), at most 2^64 - 1.
CLI::Validator Seed();

/// A --threads value: `threads` when > 0, else the machine's hardware threads (at least 1).
int ThreadsOrCores(int threads);

}  // namespace strnav::app
