// Private helper of the estimation YAML loaders (ekf_config.cc, lio_io.cc).
#pragma once

#include <yaml-cpp/yaml.h>

#include <stdexcept>
#include <string>

namespace strnav::estimation {

/// The parsed file; std::runtime_error "path: cannot open" or "path:line: what".
inline YAML::Node LoadYamlFile(const std::string& path) {
  try {
    return YAML::LoadFile(path);
  } catch (const YAML::BadFile&) {
    throw std::runtime_error(path + ": cannot open");
  } catch (const YAML::Exception& e) {
    throw std::runtime_error(path + ":" + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
}

}  // namespace strnav::estimation
