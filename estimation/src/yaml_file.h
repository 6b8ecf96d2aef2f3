// Private helper of the estimation YAML loaders (ekf_config.cc, lio_config.cc): the shared
// strict reader's pieces (strnav/common/yaml_reader.h) with the messages of ROS
// parameter files, "FILE: key 'K': what".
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
  /// Throws std::runtime_error("PATH: key 'KEY': what").
  [[noreturn]] void Fail(const std::string& key, const std::string& what) const {
    throw std::runtime_error(path + ": key '" + key + "': " + what);
  }
  /// The node as a T, else "key 'KEY': bad value 'TEXT'".
  template <typename T>
  T Scalar(const YAML::Node& n, const std::string& key) const {
    if (auto v = yaml::Convert<T>(n)) return *v;
    Fail(key, "bad value '" + yaml::Shown(n) + "'");
  }
  /// "key 'PREFIX.K': unknown parameter" for the first key of `map` not `known`.
  void RejectUnknown(const YAML::Node& map, const std::function<bool(const std::string&)>& known,
                     const std::string& prefix = "") const {
    if (const auto k = yaml::UnknownKey(map, known)) {
      Fail(prefix + k->Scalar(), "unknown parameter");
    }
  }
};

}  // namespace strnav::estimation
