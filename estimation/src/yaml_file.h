// Private helper of the estimation YAML loader of ROS parameter files (ekf_config.cc: the
// keys of robot_localization, some named by the sensors): the shared strict reader's
// pieces (strnav/common/yaml_reader.h), messages "FILE:LINE: KEY: what".
#pragma once

#include <functional>
#include <stdexcept>
#include <string>

#include "strnav/common/yaml_reader.h"

namespace strnav::estimation {

/// The parsed file; std::runtime_error "path: cannot open" or "path:line: what".
inline YAML::Node LoadYamlFile(const std::string& path) { return yaml::LoadFile(path); }

struct ParamReader {
  const std::string& path;
  /// The file's top-level mapping: a key's line for messages.
  YAML::Node root = YAML::Node();
  /// Throws std::runtime_error("PATH:LINE: KEY: what"); the line of the top-level key
  /// KEY (or of its prefix before a '.'), when the file has it.
  [[noreturn]] void Fail(const std::string& key, const std::string& what) const {
    const std::string top = key.substr(0, key.find('.'));
    if (root.IsMap()) {
      for (auto it = root.begin(); it != root.end(); ++it) {
        if (it->first.Scalar() == top) yaml::Fail(path, it->first.Mark(), key + ": " + what);
      }
    }
    throw std::runtime_error(path + ": " + key + ": " + what);
  }
  /// The node as a T, else "KEY: bad value 'TEXT'".
  template <typename T>
  T Scalar(const YAML::Node& n, const std::string& key) const {
    if (auto v = yaml::Convert<T>(n)) return *v;
    Fail(key, "bad value '" + yaml::Shown(n) + "'");
  }
  /// "PREFIX.K: unknown parameter" for the first key of `map` not `known`.
  void RejectUnknown(const YAML::Node& map, const std::function<bool(const std::string&)>& known,
                     const std::string& prefix = "") const {
    if (const auto k = yaml::UnknownKey(map, known)) {
      yaml::Fail(path, k->Mark(), prefix + yaml::Shown(*k) + ": unknown parameter");
    }
  }
};

}  // namespace strnav::estimation
