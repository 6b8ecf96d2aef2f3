// Strict YAML reading, shared by the strnav modules' config and map readers
// (vehicle/ configs and scenarios, estimation/'s robot_localization and LIO files,
// planning/'s map_server YAML). Include it from .cc files only: it brings yaml-cpp,
// which the modules link privately.
//
// Every error names the file, the line (where there is one) and the key; unknown
// keys are errors (a misspelt key must not be silently ignored); numbers are checked
// for NaN/inf and range. MapReader is the full reader (vehicle/); the pieces below
// it (LoadFile, Convert, Shown, UnknownKey) serve the readers that keep their own
// messages (ROS parameter files name a key as "key 'K': what").
#pragma once

#include <cmath>
#include <functional>
#include <limits>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

namespace strnav::yaml {

/// "FILE:LINE" (the mark's line, 1-based), or "FILE" for a mark without a line.
std::string Where(const std::string& file, const YAML::Mark& mark);

/// Throws std::runtime_error("FILE:LINE: what").
[[noreturn]] void Fail(const std::string& file, const YAML::Mark& mark, const std::string& what);

/// Loads a file; std::runtime_error "FILE: cannot open" for a missing file, "FILE: not a
/// regular file" (a folder, a FIFO, a link to /dev/zero) or "FILE: larger than 512 MiB"
/// (text::RequireRegularFile), "FILE:LINE: what" for a syntax error or a key given twice
/// in one mapping (yaml-cpp keeps the first silently).
YAML::Node LoadFile(const std::string& path);

/// Throws "FILE:LINE: KEY: duplicate key" (the line of the second) for the first mapping of
/// `node` (at any depth) that holds a key twice.
void RejectDuplicateKeys(const YAML::Node& node, const std::string& file);

/// The node as a T; std::nullopt when it is not one (a missing node, a list for a
/// number, "abc" for a number), with yaml-cpp's reason in `error` when given.
template <typename T>
std::optional<T> Convert(const YAML::Node& n, std::string* error = nullptr) {
  try {
    return n.as<T>();
  } catch (const YAML::Exception& e) {
    if (error) *error = e.msg;
  }
  return std::nullopt;
}

/// A scalar's text for messages, or "(not a scalar)".
std::string Shown(const YAML::Node& n);

/// The first key of a mapping (in file order) for which `known` is false, or that is not a
/// scalar (its Mark() is the line); std::nullopt when every key is known or `map` is not a
/// mapping.
std::optional<YAML::Node> UnknownKey(const YAML::Node& map,
                                     const std::function<bool(const std::string&)>& known);

/// Reads the keys of one mapping. Call Finish() after the last read: it rejects keys
/// that were never asked for.
class MapReader {
 public:
  /// `context` prefixes key names in messages (e.g. "plant." for a nested map).
  MapReader(std::string file, YAML::Node node, std::string context = "");

  bool Has(const char* key) const;
  /// A number in [lo, hi] (finite). Missing: `def`.
  double Number(const char* key, double def, double lo = -std::numeric_limits<double>::max(),
                double hi = std::numeric_limits<double>::max());
  /// A number > 0 and <= hi.
  double Positive(const char* key, double def, double hi = std::numeric_limits<double>::max());
  int Integer(const char* key, int def, int lo, int hi);
  bool Bool(const char* key, bool def);
  /// A string, one of `allowed` when that is not empty.
  std::string String(const char* key, const std::string& def,
                     const std::vector<std::string>& allowed = {});
  /// A list of numbers of the given size (any size when size < 0).
  std::vector<double> Numbers(const char* key, const std::vector<double>& def, int size = -1);
  /// A nested node (mapping or sequence); Null when missing.
  YAML::Node Node(const char* key);
  /// The full key name with context, for messages.
  std::string Name(const char* key) const { return context_ + key; }
  const std::string& file() const { return file_; }
  const YAML::Node& node() const { return node_; }
  [[noreturn]] void FailAt(const char* key, const std::string& what) const;
  void Finish() const;

 private:
  YAML::Node Get(const char* key);
  std::string file_;
  YAML::Node node_;
  std::string context_;
  std::set<std::string> used_;
};

}  // namespace strnav::yaml
