// Reading a profile from an open YAML mapping (internal): shared by LoadProfile and
// the scenario loader (inline profiles).
#pragma once

#include "strnav/vehicle/plant.h"
#include "yaml_util.h"

namespace strnav::vehicle {

/// Reads the profile keys (see LoadProfile) of `r`; the caller calls r.Finish().
Profile ReadProfile(yaml::MapReader& r);

}  // namespace strnav::vehicle
