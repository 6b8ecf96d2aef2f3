// `strnav config`: the options structs of strnav's YAML configs, from their one
// declaration (strnav/common/params.h): `describe [NAME]` prints every key's type, unit,
// default, allowed values and meaning as Markdown (docs/configuration.md is its output),
// `defaults NAME` a YAML of the defaults that every reader accepts, `check NAME FILE`
// reads a file and reports the first problem as `file:line: key: what`.
#pragma once

#include <CLI/CLI.hpp>

#include "plan_commands.h"  // Action

namespace strnav::app {

void AddConfigCommands(CLI::App& app, Action* action);

}  // namespace strnav::app
