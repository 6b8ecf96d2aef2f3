// Writing result files so that a failure never leaves a half-written one: the bytes
// go to `path.tmp`, which is renamed over `path` only once complete. Shared by every
// module that writes files (maps, trajectories, CSV, JSON, PNG).
#pragma once

#include <string>

namespace strnav {

/// Writes `bytes` to `path` atomically; creates missing parent folders. Throws
/// std::runtime_error naming the path when it cannot (and removes the temporary).
void WriteFileAtomic(const std::string& path, const std::string& bytes);

}  // namespace strnav
