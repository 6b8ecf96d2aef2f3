// Reading a params::Schema's keys from a YAML node inside a larger file (a profile
// inside a scenario, say). Include it from .cc files only: it brings yaml-cpp, which
// the modules link privately.
#pragma once

#include <string>

#include <yaml-cpp/yaml.h>

#include "strnav/common/params.h"

namespace strnav::params {

/// Reads the mapping `node` (of `file`; key names in messages prefixed by `context`,
/// e.g. "profile.") into obj: std::runtime_error "file:line: context.key: what".
void ReadNode(const SchemaBase& schema, const YAML::Node& node, const std::string& file,
              const std::string& context, void* obj);

template <typename T>
T ReadNode(const Schema<T>& schema, const YAML::Node& node, const std::string& file,
           const std::string& context, T base = T()) {
  ReadNode(schema, node, file, context, &base);
  return base;
}

}  // namespace strnav::params
