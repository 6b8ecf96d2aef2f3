// `strnav demo`: the main job, one mission of several goals on a map (the shipped demo
// map by default), and `strnav bench navigation`: random missions on maps (B7). The
// mission itself (planning, manoeuvres, tracking, avoidance, localization, faults) is
// mission_runner.h's.
#pragma once

#include <CLI/CLI.hpp>

#include "plan_commands.h"  // Action

namespace strnav::app {

/// `strnav demo` and `strnav bench navigation` (random missions on maps).
void AddDemoCommand(CLI::App& app, CLI::App& bench, Action* action);

}  // namespace strnav::app
