// `strnav bench floor`: the best open-loop steering found for the plant of a profile
// on a reference (vehicle/tracking_floor.h), next to the controllers' closed loops:
// how far each controller is from what perfect knowledge of the plant achieves.
#pragma once

#include <CLI/CLI.hpp>

#include "plan_commands.h"  // Action

namespace strnav::app {

void AddFloorCommand(CLI::App& bench, Action* action);

}  // namespace strnav::app
