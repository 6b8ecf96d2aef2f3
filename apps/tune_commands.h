// `strnav tune`: tunes a tracking controller's weights (and horizon, prediction step)
// in closed-loop simulation with the search engine of strnav/vehicle/tuning.h, then
// compares the default and the tuned config on held-out runs (B6 in docs/benchmarks.md).
//
// Objective of a config: the mean over the training runs (each --train trajectory at
// each --speeds speed) of the cross-track RMSE, plus failure_penalty_m for each run
// that failed (not completed: controller fallback to a stop, divergence, not arrived;
// or a command outside the bounds), plus smoothness_weight x the mean steering-rate
// RMS. Every run of every evaluation sees the same feedback noise (run k: seed S + k),
// so configs are compared on common random numbers.
//
// Files in --out DIR: evaluations.jsonl (one JSON record per evaluation, appended as
// each finishes; --resume continues from it), settings.json (what must not change
// for a resume), best.yaml (strnav track --config), report.json, evaluations.csv,
// objective.png, runs/*.csv and paths_*.png (default vs tuned). Grid and random
// searches also run elsewhere: --emit-jobs writes one command per evaluation,
// --collect merges their result files into the same report.
#pragma once

#include <CLI/CLI.hpp>

#include "plan_commands.h"  // Action

namespace strnav::app {

void AddTuneCommand(CLI::App& app, Action* action);

}  // namespace strnav::app
