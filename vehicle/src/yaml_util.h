// Strict YAML reading for vehicle/ configs and scenarios (internal header).
// Every error names the file, the line and the key; unknown keys are errors (a
// misspelt key must not be silently ignored); numbers are checked for NaN/inf and
// range.
#pragma once

#include <cmath>
#include <limits>
#include <set>
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

namespace strnav::vehicle::yaml {

/// Throws std::runtime_error("FILE:LINE: what").
[[noreturn]] void Fail(const std::string& file, const YAML::Mark& mark, const std::string& what);

/// Loads a file; a missing file or a syntax error names the file (and the line).
YAML::Node LoadFile(const std::string& path);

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

}  // namespace strnav::vehicle::yaml
