// strnav: the command-line front end. Every error becomes one message on stderr and
// a non-zero exit code (2 for bad input, 1 for a failed run); outputs are written
// atomically.
#include <filesystem>
#include <functional>
#include <iostream>
#include <memory>

#include <fmt/format.h>
#include <CLI/CLI.hpp>

#include "bench_all.h"
#include "bench_estimation.h"
#include "bench_icp3d.h"
#include "bench_qp.h"
#include "cloud_commands.h"
#include "config_commands.h"
#include "demo_commands.h"
#include "eval_commands.h"
#include "floor_commands.h"
#include "localize_command.h"
#include "output.h"
#include "plan_commands.h"
#include "register_command.h"
#include "sim_commands.h"
#include "strnav/optimization/solver_registry.h"
#include "track_commands.h"
#include "tune_commands.h"

namespace {

using strnav::app::Action;
using strnav::app::InputError;

int RunQpBench(bool random_only, bool agmpc_only, const strnav::app::BenchQpOptions& options,
               const std::string& json) {
  if (random_only && agmpc_only)
    throw InputError("bench qp: --random and --agmpc exclude each other");
  nlohmann::json j;
  if (!random_only) {
    strnav::app::BenchQpAgmpcOptions a;
    a.config = strnav::app::DataFile(strnav::app::kRealisticConfig);
    a.vehicle = strnav::app::DataFile("configs/vehicle.yaml");
    const nlohmann::json g = strnav::app::RunBenchQpAgmpc(a);
    for (const auto& [k, v] : g.items()) j[k] = v;
  }
  if (!agmpc_only) j["random"] = strnav::app::RunBenchQpRandom(options)["random"];
  if (!json.empty()) {
    strnav::app::WriteJsonAtomic(json, j);
    fmt::print("wrote {}\n", json);
  }
  const bool ok_random = agmpc_only || j["random"]["status_errors"].get<int>() == 0;
  const bool ok_agmpc =
      random_only ||
      (j["status_mismatches"].get<int>() == 0 &&
       (!j.contains("constrained") || j["constrained"]["status_mismatches"].get<int>() == 0));
  return ok_random && ok_agmpc ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  strnav::InstallTempFileCleanup();  // Ctrl-C leaves no temporary file behind
  CLI::App app{"strnav: planning, MPC tracking and estimation for Ackermann robots"};
  app.require_subcommand(1);
  Action action;

  CLI::App* bench = app.add_subcommand("bench", "Benchmarks (docs/benchmarks.md)");
  bench->require_subcommand(1);
  CLI::App* qp = bench->add_subcommand(
      "qp", "B4: QP backends on the A-GMPC QPs (horizon 20) and on random convex QPs");
  auto qp_options = std::make_shared<strnav::app::BenchQpOptions>();
  auto random = std::make_shared<bool>(false);
  auto agmpc_only = std::make_shared<bool>(false);
  auto qp_json = std::make_shared<std::string>();
  qp->add_flag("--random", *random,
               "Only the random convex QPs (feasible, infeasible, degenerate)");
  qp->add_flag("--agmpc", *agmpc_only,
               "Only the A-GMPC QPs of closed-loop runs (the lemniscate at 1.1 m/s, and the "
               "square at 1.5 m/s under the key constrained)");
  qp->add_option("--problems", qp_options->problems, "Number of random QPs")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  qp->add_option("--seed", qp_options->seed, "Seed of the problem generator")
      ->capture_default_str();
  qp->add_option("--ipopt-every", qp_options->ipopt_every,
                 "Also solve every k-th problem with Ipopt (0: never)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  qp->add_option("--json", *qp_json, "Write the figures as JSON to this file");
  qp->callback([&action, qp_options, random, agmpc_only, qp_json] {
    action = [=] { return RunQpBench(*random, *agmpc_only, *qp_options, *qp_json); };
  });

  strnav::app::AddBenchIcp3dCommand(*bench, &action);
  strnav::app::AddPlanCommands(app, *bench, &action);
  strnav::app::AddBenchEstimationCommand(*bench, &action);
  strnav::app::AddBenchAllCommand(*bench, &action);
  strnav::app::AddMapFromCloudCommand(*app.get_subcommand("map"), &action);
  strnav::app::AddDemoCommand(app, *bench, &action);
  strnav::app::AddTrackCommands(app, *bench, &action);
  strnav::app::AddFloorCommand(*bench, &action);
  strnav::app::AddSimCommands(app, &action);
  strnav::app::AddEvalCommands(app, &action);
  strnav::app::AddTuneCommand(app, &action);
  strnav::app::AddConfigCommands(app, &action);
  strnav::app::AddRegisterCommand(app, &action);
  strnav::app::AddLocalizeCommand(app, &action);

  CLI::App* solvers = app.add_subcommand("solvers", "List the registered solver backends");
  solvers->callback([&action] {
    action = [] {
      fmt::print("QP:  {}\nNLP: {}\n", fmt::join(strnav::opt::QpSolverNames(), ", "),
                 fmt::join(strnav::opt::NlpSolverNames(), ", "));
      return 0;
    };
  });

  // Every --seed is a whole number of its type: CLI11 reads "-1" into an unsigned seed as
  // 2^64 - 1 and would run with it.
  std::function<void(CLI::App*)> check_seeds = [&](CLI::App* a) {
    if (CLI::Option* o = a->get_option_no_throw("--seed")) o->check(strnav::app::Seed());
    for (CLI::App* sub : a->get_subcommands([](CLI::App*) { return true; })) check_seeds(sub);
  };
  check_seeds(&app);

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << "strnav: " << e.what() << "\n(run 'strnav --help' for usage)\n";
    return 2;
  }
  try {
    return action ? action() : 2;
  } catch (const InputError& e) {
    std::cerr << "strnav: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "strnav: " << e.what() << "\n";
    return 1;
  }
}
