// The tracking subcommands: `strnav track` (one closed loop) and
// `strnav bench tracking` (B3: every profile, trajectory, speed and controller).
#pragma once

#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "plan_commands.h"  // Action
#include "strnav/vehicle/closed_loop.h"

namespace strnav::app {

void AddTrackCommands(CLI::App& app, CLI::App& bench, Action* action);

/// The B3 metrics of one run as JSON (rmse_crosstrack_m, ..., solve_us, completed).
nlohmann::json LoopMetricsJson(const vehicle::LoopMetrics& m);

/// The controller configuration for a run: the vehicle file's horizon, rate and
/// geometry, then `config_file` (if not empty), then the controller name (if not
/// empty) and, with `delay_compensation`, the profile's delay.
vehicle::ControllerConfig MakeControllerConfig(const std::string& vehicle_file,
                                               const std::string& config_file,
                                               const std::string& controller,
                                               const vehicle::Profile& profile,
                                               bool delay_compensation);

/// "ideal" | "realistic" (the shipped files) or a profile YAML.
vehicle::Profile LoadProfileByName(const std::string& name_or_file);

}  // namespace strnav::app
