// The planning subcommands of the CLI: `strnav plan`, `strnav map demo`,
// `strnav bench planning` (B1) and `strnav bench movingai` (B2).
#pragma once

#include <functional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "strnav/planning/occupancy_grid.h"
#include "strnav/vehicle/vehicle_config.h"

namespace strnav::app {

/// What a parsed subcommand does; returns the exit code, throws InputError (exit 2)
/// or std::runtime_error (exit 1).
using Action = std::function<int()>;

/// Adds the subcommands to `app` / `bench`; the one given on the command line sets
/// `*action` when parsed.
void AddPlanCommands(CLI::App& app, CLI::App& bench, Action* action);

/// "x,y" or "x,y,yaw" (metres, radians) of the option --`what`; anything else is an
/// InputError naming the option.
std::vector<double> ParsePose(const std::string& text, const char* what);

/// A map_server YAML or MovingAI .map; a bad file is an InputError naming it.
planning::OccupancyGrid LoadMapFile(const std::string& path);
/// The vehicle YAML; a bad file is an InputError naming key and line.
vehicle::VehicleConfig LoadVehicleFile(const std::string& path);

/// B1 on the shipped demo map with the default vehicle, writing
/// OUT/planning.json and OUT/planning.png (for `strnav demo`).
int RunDemoPlanning(const std::string& out_dir);

}  // namespace strnav::app
