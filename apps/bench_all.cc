#include "bench_all.h"

#include <sys/utsname.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "output.h"
#include "strnav/planning/map_generator.h"
#include "strnav/planning/map_io.h"

namespace strnav::app {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

struct BenchAllArgs {
  std::string out = "out/bench_all";
  std::string data;  // default: DataDir()
  bool quick = false;
  int missions = 50;
  uint64_t seed = 1;
};

struct Step {
  Step(std::string n, std::string t, std::string a)
      : name(std::move(n)), title(std::move(t)), args(std::move(a)) {}
  std::string name, title, args;  // args: after `strnav bench`
  int rc = -1;
  double seconds = 0.0;
  std::string tail;  // the end of its output
};

// A POSIX shell word: single quotes, an embedded ' written as '\'' (close, escaped
// quote, reopen), so that any path survives std::system's /bin/sh.
std::string Quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

// Runs this binary with `args`, output to DIR/<name>.log.
void Run(const std::string& self, const fs::path& dir, Step* s) {
  const fs::path log = dir / (s->name + ".log");
  const std::string cmd = Quote(self) + " bench " + s->args + " > " + Quote(log.string()) + " 2>&1";
  fmt::print("[bench all] {}: strnav bench {}\n", s->title, s->args);
  std::fflush(stdout);
  const auto t0 = std::chrono::steady_clock::now();
  const int status = std::system(cmd.c_str());
  s->seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  s->rc = WIFEXITED(status) ? WEXITSTATUS(status) : 128;
  std::ifstream in(log);
  std::string line;
  std::vector<std::string> lines;
  while (std::getline(in, line)) lines.push_back(line);
  for (size_t i = lines.size() > 5 ? lines.size() - 5 : 0; i < lines.size(); ++i)
    s->tail += lines[i] + "\n";
  fmt::print("[bench all]   exit {} after {:.0f} s\n", s->rc, s->seconds);
}

json Load(const fs::path& p) {
  std::ifstream in(p);
  if (!in) return nullptr;
  try {
    return json::parse(in);
  } catch (const std::exception&) {
    return nullptr;
  }
}

double Num(const json& j, const std::string& pointer) {
  try {
    const json& v = j.at(json::json_pointer(pointer));
    return v.is_number() ? v.get<double>() : NAN;
  } catch (const std::exception&) {
    return NAN;
  }
}

std::string F(double v, int digits = 3) {
  return std::isfinite(v) ? fmt::format("{:.{}f}", v, digits) : "-";
}

std::string Machine() {
  std::ostringstream o;
  utsname u{};
  if (uname(&u) == 0) o << u.sysname << " " << u.release << " " << u.machine;
  std::ifstream cpu("/proc/cpuinfo");
  std::string line;
  while (std::getline(cpu, line)) {
    if (line.rfind("model name", 0) == 0) {
      o << "; " << line.substr(line.find(':') + 2);
      break;
    }
  }
  o << "; " << std::thread::hardware_concurrency() << " hardware threads";
  const long pages = sysconf(_SC_PHYS_PAGES), page = sysconf(_SC_PAGE_SIZE);
  if (pages > 0 && page > 0) o << fmt::format("; {:.1f} GiB RAM", pages * 1.0 * page / (1 << 30));
  std::ifstream load("/proc/loadavg");
  std::string l1;
  if (load >> l1) o << "; load average " << l1 << " at the start";
  return o.str();
}

// The PNG files in `dir` whose names start with `prefix`, sorted.
std::vector<std::string> Pngs(const fs::path& dir, const std::string& prefix) {
  std::vector<std::string> out;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const std::string name = e.path().filename().string();
    if (e.path().extension() == ".png" && name.rfind(prefix, 0) == 0) out.push_back(name);
  }
  std::sort(out.begin(), out.end());
  return out;
}

void Report(const fs::path& dir, const std::vector<Step>& steps, const BenchAllArgs& a,
            double total_s) {
  std::ostringstream md;
  // The commands as a reader can run them: the data folder as DATA, the output folder
  // as OUT.
  const auto shown = [&a](std::string args) {
    for (const auto& [from, to] :
         {std::pair<std::string, std::string>{fs::absolute(a.out).string(), "OUT"},
          {DataDir(), "DATA"}}) {
      for (size_t at = args.find(from); !from.empty() && at != std::string::npos;
           at = args.find(from, at + to.size())) {
        args.replace(at, from.size(), to);
      }
    }
    return args;
  };
  md << "# strnav benchmark report\n\n"
     << "Written by `strnav bench all --out OUT" << (a.quick ? " --quick" : "") << "` in "
     << F(total_s / 60.0, 1) << " min.\n\n"
     << "Machine: " << Machine() << ".\n\n"
     << "Timings are medians on this machine; compare ratios measured in the same run. "
        "The paper's numbers are from its Tables I-III (docs/benchmarks.md). In the "
        "commands, DATA is strnav's data folder (data/ of the source tree).\n\n"
     << "| benchmark | command | exit | time (s) |\n|---|---|---|---|\n";
  for (const Step& s : steps) {
    md << "| " << s.title << " | `strnav bench " << shown(s.args) << "` | " << s.rc << " | "
       << F(s.seconds, 0) << " |\n";
  }
  for (const Step& s : steps) {
    if (s.rc != 0)
      md << "\n**" << s.title << " exited " << s.rc << "**:\n```\n" << s.tail << "```\n";
  }
  // B1
  const json b1 = Load(dir / "b1.json");
  md << "\n## B1 planning (paper Table I)\n\n"
     << "| map | planner | length (m) | turning (deg) | inflections | time median (ms) | "
        "success |\n|---|---|---|---|---|---|---|\n"
     << "| paper | baseline A* | 25.52 | 3712.50 | 79.45 | 221.15 (mean) | |\n"
     << "| paper | improved A* | 22.35 | 170.55 | 4.55 | 330.54 (mean) | |\n";
  if (b1.is_object() && b1.contains("maps")) {
    for (const json& m : b1["maps"]) {
      for (const char* p : {"baseline", "improved", "improved_smoothed"}) {
        const std::string b = std::string("/planners/") + p;
        md << "| " << fs::path(m.value("map", "")).stem().string() << " | " << p << " | "
           << F(Num(m, b + "/path_length_m"), 2) << " | " << F(Num(m, b + "/turning_angle_deg"), 1)
           << " | " << F(Num(m, b + "/inflection_points"), 2) << " | "
           << F(Num(m, b + "/planning_time_ms/median"), 2) << " | " << F(Num(m, b + "/success"), 0)
           << " |\n";
      }
    }
  }
  for (const std::string& png : Pngs(dir, "b1")) md << "\n![" << png << "](" << png << ")\n";
  const json suite = Load(dir / "b1_suite.json");
  md << "\n## B1 planning suite by map kind (`bench planning --suite`)\n\n"
     << "Improved A* + the smoother (curvature limit 0.8 1/m, hard), 20 queries per map. "
        "Turning and inflections in % of the baseline's; the any-angle floor is the turning "
        "of the any-angle path (Lazy Theta*) on the same queries, in % of the baseline's.\n\n"
     << "| kind | maps | queries | smoothed | max curvature (1/m) | smoothing median / p95 / "
        "max (ms) | hybrid found (of the rest) | drivable | improved / baseline time | "
        "turning % | any-angle floor % | inflections % |\n"
        "|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  if (suite.is_object() && suite.contains("kinds")) {
    for (const json& k : suite["kinds"]) {
      md << "| " << k.value("kind", "") << " | " << F(Num(k, "/maps"), 0) << " | "
         << F(Num(k, "/queries"), 0) << " | " << F(Num(k, "/smoothed"), 0) << " | "
         << F(Num(k, "/max_curvature_inv_m"), 2) << " | "
         << F(Num(k, "/smoothing_time_ms/median"), 1) << " / "
         << F(Num(k, "/smoothing_time_ms/p95"), 1) << " / "
         << F(Num(k, "/smoothing_time_ms/max"), 1) << " | " << F(Num(k, "/hybrid_found"), 0)
         << " | " << F(Num(k, "/drivable"), 0) << " | "
         << F(Num(k, "/improved_over_baseline_median_time"), 2) << " | "
         << F(Num(k, "/turning_angle_percent_of_baseline"), 1) << " | "
         << F(Num(k, "/any_angle_turning_percent_of_baseline"), 1) << " | "
         << F(Num(k, "/inflection_points_percent_of_baseline"), 1) << " |\n";
    }
  }
  // B2
  md << "\n## B2 MovingAI (octile, no corner cutting): baseline A* and Jump Point Search\n\n"
     << "Each query's fastest of 3 runs; the speed-up with the bit lines jps builds per map "
        "spread over the file's queries. Peer factor: warthog's JPS2 over strnav's A* (mean "
        "query time, ShortestPathLab warthog-core on a 2-core machine).\n\n"
     << "| map | scenarios | length errors A* / jps | max length error | A* mean / median (us) "
        "| jps mean / median (us) | jps build (ms) | speed-up (mean) | with build | peer factor "
        "|\n|---|---|---|---|---|---|---|---|---|---|\n";
  const std::map<std::string, double> peer = {{"arena", 1.5},       {"den312d", 10},
                                              {"8room_000", 3.7},   {"Berlin_0_256", 24},
                                              {"Berlin_0_512", 48}, {"random512-10-0", 0.64}};
  for (const Step& s : steps) {
    if (s.name.rfind("b2_", 0) != 0) continue;
    const json j = Load(dir / (s.name + ".json"));
    const std::string map = s.name.substr(3);
    md << "| " << map << " | " << F(Num(j, "/scenarios"), 0) << " | "
       << F(Num(j, "/compare/length_errors"), 0) << " / " << F(Num(j, "/length_errors"), 0) << " | "
       << fmt::format("{:.2g}", std::max(Num(j, "/max_abs_length_error"),
                                         Num(j, "/compare/max_abs_length_error")))
       << " | " << F(Num(j, "/compare/mean_query_us"), 1) << " / "
       << F(Num(j, "/compare/median_query_us"), 1) << " | " << F(Num(j, "/mean_query_us"), 1)
       << " / " << F(Num(j, "/median_query_us"), 1) << " | " << F(Num(j, "/jps_prepare_ms"), 2)
       << " | " << F(Num(j, "/speedup_mean"), 2) << " | "
       << F(Num(j, "/speedup_mean_with_prepare"), 2) << " | "
       << (peer.count(map) ? F(peer.at(map), 2) : "") << " |\n";
  }
  // B3
  const json b3 = Load(dir / "b3.json");
  md << "\n## B3 tracking (paper Tables II-III: simulation lemniscate MPC 0.1215 / A-GMPC "
        "0.0764, square 0.2427 / 0.1944; real robot at 0.6 / 1.1 / 1.5 m/s: lemniscate "
        "0.3194/0.2349, 0.3281/0.3048, 0.5149/0.3582; square 0.4260/0.2588, 0.4413/0.2777, "
        "1.1475/0.6182)\n\n"
     << "| profile | trajectory | speed | controller | cross-track RMSE (m) | max (m) | "
        "solve median (us) | completed |\n|---|---|---|---|---|---|---|---|\n";
  if (b3.is_object() && b3.contains("rows")) {
    for (const json& r : b3["rows"]) {
      md << "| " << r.value("profile", "") << " | " << r.value("trajectory", "") << " | "
         << F(Num(r, "/speed_mps"), 1) << " | " << r.value("controller", "") << " | "
         << F(Num(r, "/rmse_crosstrack_m"), 4) << " | " << F(Num(r, "/max_crosstrack_m"), 3)
         << " | " << F(Num(r, "/solve_us/median"), 1) << " | "
         << (r.value("completed", false) ? "yes" : "no") << " |\n";
    }
  }
  // The tracked paths and the solve-time box plot.
  for (const std::string& png : Pngs(dir / "b3", "")) {
    md << "\n![" << png << "](b3/" << png << ")\n";
  }
  // B4
  const json b4 = Load(dir / "b4.json");
  md << "\n## B4 QP solvers\n\n| figure | value |\n|---|---|\n"
     << "| active set median (us) | " << F(Num(b4, "/active_set/median_us"), 1) << " |\n"
     << "| active set p99 (us) | " << F(Num(b4, "/active_set/p99_us"), 1) << " |\n"
     << "| Ipopt median (us) | " << F(Num(b4, "/ipopt/median_us"), 1) << " |\n"
     << "| max solution difference | " << fmt::format("{:.2g}", Num(b4, "/max_solution_diff"))
     << " |\n"
     << "| random QPs | " << F(Num(b4, "/random/problems"), 0) << " |\n"
     << "| random status errors | " << F(Num(b4, "/random/status_errors"), 0) << " |\n";
  // B5
  const json b5 = Load(dir / "b5.json");
  md << "\n## B5 estimation\n\nrobot_localization bag1: distance to the peer's reference "
     << F(Num(b5, "/robot_localization_bag1/distance_to_reference_m"), 3) << " m (goal <= 0.25), "
     << F(Num(b5, "/robot_localization_bag1/realtime_factor"), 0) << "x realtime.\n\n"
     << "| log | estimator | translation mean (m) | rotation mean (deg) | scans/s |\n"
        "|---|---|---|---|---|\n";
  if (b5.is_object() && b5.contains("slam2d")) {
    for (const auto& [log, ests] : b5["slam2d"].items()) {
      for (const auto& [est, r] : ests.items()) {
        md << "| " << log << " | " << est << " | " << F(Num(r, "/translation_m/mean"), 3) << " | "
           << F(Num(r, "/rotation_deg/mean"), 2) << " | " << F(Num(r, "/scans_per_s"), 0) << " |\n";
      }
    }
  }
  if (b5.is_object() && b5.contains("icp3d")) {
    md << "\n| pair | method | translation error (m) | rotation error (deg) | time (ms) |\n"
          "|---|---|---|---|---|\n";
    for (const auto& [pair, methods] : b5["icp3d"].items()) {
      for (const auto& [method, r] : methods.items()) {
        if (method == "inputs") continue;
        md << "| " << pair << " | " << method << " | " << F(Num(r, "/translation_error_m"), 4)
           << " | " << F(Num(r, "/rotation_error_deg"), 3) << " | " << F(Num(r, "/time_ms"), 0)
           << " |\n";
      }
    }
  }
  if (b5.is_object() && b5.contains("lio") && b5["lio"].is_object()) {
    // `bench estimation`'s lio key: LIO and LiDAR-only on the simulated sequences.
    md << "\nLIO on the simulated sequences (goal: drift <= 0.5 % of distance, >= 5x realtime "
          "on the wall clock; realtime excludes reading the bag):\n\n"
          "| sequence | LIO ATE (m) | LIO drift (%) | LIO realtime wall / CPU | LiDAR-only ATE "
          "(m) | drift (%) | realtime wall / CPU |\n|---|---|---|---|---|---|---|\n";
    const auto cells = [&](const json& r) {
      const auto x = [&](const char* key) {
        const double v = Num(r, key);
        return std::isfinite(v) ? F(v, 1) + "x" : "-";
      };
      md << " | " << F(Num(r, "/ate_rmse_m"), 4) << " | " << F(Num(r, "/drift_percent"), 3) << " | "
         << x("/realtime_factor") << " / " << x("/cpu_realtime_factor");
    };
    for (const json& r : b5["lio"].value("sequences", json::array())) {
      if (!r.is_object()) continue;
      md << "| " << r.value("name", std::string("?"));
      cells(r);
      cells(r.value("lidar_only", json::object()));
      md << " |\n";
    }
  }
  // B7
  const json b7 = Load(dir / "b7.json");
  md << "\n## B7 navigation (random missions; goal >= 98 % success, no collisions, >= 10x "
        "realtime)\n\n| map | missions | success | collisions | time to goal (s) | "
        "cross-track RMSE (m) | localization ATE (m) | realtime "
        "|\n|---|---|---|---|---|---|---|---|\n";
  auto nav_row = [&](const std::string& name, const json& m) {
    md << "| " << name << " | " << F(Num(m, "/missions"), 0) << " | "
       << F(100.0 * Num(m, "/success_rate"), 1) << " % | " << F(Num(m, "/collisions"), 0) << " | "
       << F(Num(m, "/mean_time_to_goal_s"), 1) << " | " << F(Num(m, "/rmse_crosstrack_m"), 3)
       << " | " << F(Num(m, "/localization_ate_m"), 3) << " | " << F(Num(m, "/realtime_factor"), 0)
       << "x |\n";
  };
  if (b7.is_object() && b7.contains("maps")) {
    for (const auto& [name, m] : b7["maps"].items()) nav_row(name, m);
    nav_row("all", b7);
  }
  const json b7g = Load(dir / "b7_generated.json");
  if (b7g.is_object() && b7g.contains("maps")) {
    for (const auto& [name, m] : b7g["maps"].items()) nav_row(name + " (generated, seed 1)", m);
  }
  WriteFileAtomic((dir / "report.md").string(), md.str());
}

int RunBenchAll(const BenchAllArgs& a) {
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  if (ec) throw std::runtime_error("bench all: cannot find its own executable");
  const fs::path data = SharedDataDir(a.data);
  if (a.missions < 1) throw InputError("--missions must be >= 1");
  const fs::path dir = a.out;
  MakeOutputDir(dir.string());
  const std::string d = fs::absolute(dir).string();
  const std::string maps =
      fmt::format("--map {} --map {} --map {}", Quote(DataFile("maps/demo.yaml")),
                  Quote((data / "ros_maps/depot.yaml").string()),
                  Quote((data / "ros_maps/warehouse.yaml").string()));
  std::vector<Step> steps;
  steps.emplace_back("b1", "B1 planning",
                     fmt::format("planning {} --json {} --png {}", maps, Quote(d + "/b1.json"),
                                 Quote(d + "/b1.png")));
  steps.emplace_back("b1_suite", "B1 planning suite",
                     fmt::format("planning --suite{} --json {}", a.quick ? " --suite-seeds 1" : "",
                                 Quote(d + "/b1_suite.json")));
  for (const char* m :
       {"arena", "den312d", "8room_000", "Berlin_0_256", "Berlin_0_512", "random512-10-0"}) {
    const std::string map = (data / "movingai" / (std::string(m) + ".map")).string();
    steps.emplace_back(
        std::string("b2_") + m, std::string("B2 ") + m,
        fmt::format("movingai --planner jps --compare baseline --repeat 3 --map {} "
                    "--scen {} --json {}",
                    Quote(map), Quote(map + ".scen"), Quote(d + "/b2_" + m + ".json")));
  }
  steps.emplace_back(
      "b3", "B3 tracking",
      fmt::format("tracking --json {} --out {}", Quote(d + "/b3.json"), Quote(d + "/b3")));
  steps.emplace_back(
      "b4", "B4 QP solvers",
      fmt::format("qp --json {}{}", Quote(d + "/b4.json"), a.quick ? " --problems 1000" : ""));
  steps.emplace_back(
      "b5", "B5 estimation",
      fmt::format("estimation --data {} --json {}", Quote(data.string()), Quote(d + "/b5.json")));
  steps.emplace_back(
      "b7", "B7 navigation",
      fmt::format("navigation --missions {} --seed {} --map {} --map {} --json {}",
                  a.quick ? std::min(a.missions, 5) : a.missions, a.seed,
                  Quote(DataFile("maps/demo.yaml")), Quote((data / "ros_maps/depot.yaml").string()),
                  Quote(d + "/b7.json")));
  // B7 on maps nobody tuned on: a generated office floor plan and a maze of narrow
  // passages (planning/map_generator.h, seed 1), written into OUT/maps.
  std::string generated;
  MakeOutputDir((dir / "maps").string());
  for (const planning::MapKind kind : {planning::MapKind::kOffice, planning::MapKind::kMaze}) {
    planning::GeneratedMapOptions g;
    g.kind = kind;
    g.seed = 1;
    const std::string yaml = d + "/maps/" + planning::ToString(kind) + "_seed1.yaml";
    planning::SaveRosMap(yaml, planning::GenerateMap(g), "pgm");
    generated += " --map " + Quote(yaml);
  }
  steps.emplace_back("b7_generated", "B7 navigation on generated maps",
                     fmt::format("navigation --missions {} --seed {}{} --json {}",
                                 a.quick ? std::min(a.missions, 5) : a.missions, a.seed, generated,
                                 Quote(d + "/b7_generated.json")));
  const auto t0 = std::chrono::steady_clock::now();
  for (Step& s : steps) Run(self.string(), dir, &s);
  const double total = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  Report(dir, steps, a, total);
  fmt::print("wrote {}\n", (dir / "report.md").string());
  for (const Step& s : steps) {
    if (s.rc == 2) return 2;  // bad input (a missing data file)
  }
  return 0;
}

}  // namespace

void AddBenchAllCommand(CLI::App& bench, Action* action) {
  auto a = std::make_shared<BenchAllArgs>();
  CLI::App* c = bench.add_subcommand(
      "all",
      "B1-B5 and the B7 missions (the shipped maps, and a generated office and maze in "
      "OUT/maps), then OUT/report.md with every table next to the paper's numbers (about 30 "
      "min; --quick: fewer missions and QPs)");
  c->add_option("--out", a->out, "Output folder")->capture_default_str();
  c->add_option("--data", a->data,
                "Datasets folder (default: the data folder, $STRNAV_DATA_DIR or "
                "PREFIX/share/strnav)");
  c->add_flag("--quick", a->quick,
              "5 missions per map, 1000 random QPs, one generated map per kind in the suite");
  c->add_option("--missions", a->missions, "B7 missions per map")->capture_default_str();
  c->add_option("--seed", a->seed, "B7 seed")->capture_default_str();
  c->callback([action, a] { *action = [a] { return RunBenchAll(*a); }; });
}

}  // namespace strnav::app
