// Reading a profile from an open YAML mapping (internal): shared by LoadProfile and
// the scenario loader (inline profiles).
#pragma once

#include "strnav/common/yaml_reader.h"
#include "strnav/vehicle/plant.h"

namespace strnav::vehicle {

/// Reads the profile keys (see LoadProfile) of `r`; the caller calls r.Finish().
Profile ReadProfile(yaml::MapReader& r);

}  // namespace strnav::vehicle
