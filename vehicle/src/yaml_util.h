// vehicle/'s name for the shared strict YAML reader (strnav/optimization/yaml_reader.h):
// yaml::MapReader, yaml::LoadFile, ... inside strnav::vehicle.
#pragma once

#include "strnav/optimization/yaml_reader.h"

namespace strnav::vehicle {
namespace yaml = opt::yaml;
}  // namespace strnav::vehicle
