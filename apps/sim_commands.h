// The simulator subcommand of the CLI: `strnav sim --scenario S.yaml [--record B.bag]
// [--out DIR] [--seed N] [--duration S]`.
#pragma once

#include <CLI/CLI.hpp>

#include "plan_commands.h"  // Action

namespace strnav::app {

/// Adds `sim` to `app`; when parsed it sets `*action`.
void AddSimCommands(CLI::App& app, Action* action);

}  // namespace strnav::app
