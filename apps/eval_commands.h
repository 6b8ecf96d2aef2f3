// The evaluation subcommands of the CLI (BENCHMARKS.md B5):
//   strnav eval traj --ref R --est E --format tum|kitti [--align none|se2|se3|sim3]
//                    [--max-dt S] [--rpe-frames N | --rpe-m D] [--json F]
//   strnav eval slam2d --log L --relations R --estimator odometry [--json F] [--out DIR]
//   strnav eval ekf --bag B --config C.yaml [--json F] [--out DIR]
#pragma once

#include <CLI/CLI.hpp>

#include "plan_commands.h"  // Action

namespace strnav::app {

/// Adds `eval` (with `traj`, `slam2d` and `ekf`) to `app`; when parsed it sets `*action`.
void AddEvalCommands(CLI::App& app, Action* action);

}  // namespace strnav::app
