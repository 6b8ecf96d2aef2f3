// `strnav bench all --out DIR`: every benchmark of docs/benchmarks.md (B1-B5 and the B7
// missions) run by this same binary, each writing DIR/<bench>.json (and its figures),
// then DIR/report.md: the tables next to the paper's numbers, the figures, the
// machine and the time each took. A benchmark that fails is reported as failed (with
// its exit code and the end of its output) and the others still run.
#pragma once

#include <CLI/CLI.hpp>

#include "plan_commands.h"  // Action

namespace strnav::app {

void AddBenchAllCommand(CLI::App& bench, Action* action);

}  // namespace strnav::app
