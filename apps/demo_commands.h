// `strnav demo`: the main job. A simulated robot drives a mission of several goals on
// a map: for each goal the improved A* plans on the inflated grid, NLopt smooths the
// path, the reference trajectory is tracked by a controller (A-GMPC by default) at
// 30 Hz on the plant of a simulation profile (realistic by default), and moving
// obstacles crossing the route are avoided by the Bezier detour (Eq. 8), re-planned
// every 0.5 s. The pose fed to the controller is the profile's feedback (the truth
// with noise) until the estimator runs in the loop (issue 9 says it should).
#pragma once

#include <CLI/CLI.hpp>

#include "plan_commands.h"  // Action

namespace strnav::app {

/// `strnav demo` and `strnav bench navigation` (random missions on maps).
void AddDemoCommand(CLI::App& app, CLI::App& bench, Action* action);

}  // namespace strnav::app
