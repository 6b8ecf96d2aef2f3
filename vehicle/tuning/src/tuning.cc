#include "strnav/vehicle/tuning.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <exception>
#include <map>
#include <mutex>
#include <stdexcept>
#include <thread>

#include <fmt/format.h>

#include "strnav/common/parallel_for.h"
#include "strnav/common/yaml_reader.h"
#include "strnav/optimization/nlopt_backend.h"

namespace strnav::vehicle::tuning {
namespace {

using Clock = std::chrono::steady_clock;

double Seconds(Clock::time_point since) {
  return std::chrono::duration<double>(Clock::now() - since).count();
}

// A group of the search space: its YAML / config key and the scalars it expands to.
struct Group {
  const char* alias;  // the --params name
  const char* key;    // the YAML and config key
  int size;           // entries (1: a scalar)
  bool weight;        // log scale by default, >= 0
  bool integer;
};

const std::vector<Group>& Groups() {
  static const std::vector<Group> groups = {
      {"Q", "q", 3, true, false},
      {"R", "r", 2, true, false},
      {"Rdelta", "r_delta", 2, true, false},
      {"dt", "dt_s", 1, false, false},
      {"horizon", "horizon", 1, false, true},
      {"alat", "max_lateral_accel_mps2", 1, false, false},
  };
  return groups;
}

const Group& FindGroup(const std::string& name) {
  for (const Group& g : Groups()) {
    if (name == g.alias || name == g.key) return g;
  }
  std::string list;
  for (const Group& g : Groups()) list += (list.empty() ? "" : ", ") + std::string(g.alias);
  throw std::invalid_argument("unknown parameter group '" + name + "' (use " + list + ")");
}

std::string EntryName(const Group& g, int i) {
  return g.size == 1 ? std::string(g.key) : std::string(g.key) + std::to_string(i);
}

// Reads one group's bounds; every check names the file, line and key.
std::vector<Parameter> ReadGroup(yaml::MapReader& top, const Group& g) {
  yaml::MapReader m(top.file(), top.Node(g.key), std::string(g.key) + ".");
  // A key without a value (`upper:`) is missing too: it read as the default, an empty
  // list (the tune_space_yaml fuzz target's finding: an entry read past its end).
  for (const char* k : {"lower", "upper"}) {
    if (!m.Has(k) || m.Node(k).IsNull()) m.FailAt(k, "is missing");
  }
  std::vector<double> lo, hi;
  if (g.size == 1) {
    lo = {m.Number("lower", 0.0)};
    hi = {m.Number("upper", 0.0)};
  } else {
    lo = m.Numbers("lower", {}, g.size);
    hi = m.Numbers("upper", {}, g.size);
  }
  const std::string scale_name = m.String("scale", g.weight ? "log" : "linear", {"log", "linear"});
  const Scale scale = scale_name == "log" ? Scale::kLog : Scale::kLinear;
  m.Finish();
  std::vector<Parameter> out;
  for (int i = 0; i < g.size; ++i) {
    const std::string at = g.size == 1 ? "" : "entry " + std::to_string(i) + ": ";
    if (!(lo[i] < hi[i])) {
      m.FailAt("lower", at + fmt::format("{:g} must be below upper = {:g}", lo[i], hi[i]));
    }
    if (scale == Scale::kLog && !(lo[i] > 0.0)) {
      m.FailAt("lower", at + fmt::format("{:g} must be > 0 for scale: log", lo[i]));
    }
    if (g.weight && lo[i] < 0.0) m.FailAt("lower", at + "must be >= 0 for a weight");
    if (g.integer) {
      for (const char* k : {"lower", "upper"}) {
        const double v = std::string(k) == "lower" ? lo[i] : hi[i];
        if (v != std::floor(v) || v < 1 || v > 500) {
          m.FailAt(k, fmt::format("{:g} must be an integer in [1, 500]", v));
        }
      }
    }
    if (std::string(g.key) == "dt_s" && !(lo[i] > 0.0)) m.FailAt("lower", "must be > 0");
    out.push_back({EntryName(g, i), lo[i], hi[i], scale, g.integer});
  }
  return out;
}

// The config field behind a parameter name.
double* Field(const std::string& name, ControllerConfig* c, int* horizon_slot) {
  for (int i = 0; i < 3; ++i) {
    if (name == "q" + std::to_string(i)) return &c->q[i];
  }
  for (int i = 0; i < 2; ++i) {
    if (name == "r" + std::to_string(i)) return &c->r[i];
    if (name == "r_delta" + std::to_string(i)) return &c->r_delta[i];
  }
  if (name == "dt_s") return &c->dt_s;
  if (name == "max_lateral_accel_mps2") return &c->max_lateral_accel_mps2;
  if (name == "horizon") {
    *horizon_slot = 1;
    return nullptr;
  }
  throw std::invalid_argument("unknown tuning parameter '" + name + "'");
}

bool SamePoint(const std::vector<double>& a, const std::vector<double>& b) {
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i) {
    if (std::abs(a[i] - b[i]) > 1e-12) return false;
  }
  return true;
}

std::string NloptAlgorithm(const std::string& method) {
  return method.rfind("nlopt:", 0) == 0 ? method.substr(6) : "";
}

// Thread-safe bookkeeping of one search: reuse, the callback, the best so far.
class Book {
 public:
  Book(const SearchOptions& o, const std::vector<Evaluation>& previous,
       const std::function<void(const Evaluation&, const SearchProgress&)>& cb)
      : cb_(cb), start_(Clock::now()) {
    progress_.total = o.budget;
    for (const Evaluation& e : previous) previous_[e.index] = e;
  }

  /// The previous evaluation of `index` (checked against `unit`), or nullptr.
  const Evaluation* Previous(int index, const std::vector<double>& unit) const {
    auto it = previous_.find(index);
    if (it == previous_.end()) return nullptr;
    if (!SamePoint(it->second.unit, unit)) {
      throw std::runtime_error("the previous evaluation " + std::to_string(index) +
                               " was made at another point: it belongs to another search "
                               "(method, seed, space or budget differ)");
    }
    return &it->second;
  }

  Evaluation Evaluate(const SearchSpace& space, const Objective& f, uint64_t seed, int index,
                      const std::vector<double>& unit) {
    if (const Evaluation* p = Previous(index, unit)) {
      std::lock_guard<std::mutex> lock(mutex_);
      ++reused_;
      Note(*p);
      return *p;
    }
    Evaluation e;
    e.index = index;
    e.unit = unit;
    e.values = space.FromUnit(unit);
    e.seed = EvaluationSeed(seed, index);
    const auto t0 = Clock::now();
    e.result = f(e.values, e.seed, index);
    e.wall_s = Seconds(t0);
    if (!std::isfinite(e.result.value)) {
      throw std::runtime_error("the objective returned a non-finite value at evaluation " +
                               std::to_string(index));
    }
    std::lock_guard<std::mutex> lock(mutex_);
    ++progress_.new_done;
    Note(e);
    progress_.elapsed_s = Seconds(start_);
    if (cb_) cb_(e, progress_);
    return e;
  }

  int reused() const { return reused_; }

 private:
  void Note(const Evaluation& e) {
    ++progress_.done;
    const bool better =
        progress_.best_index < 0 || (best_failed_ && !e.result.failed) ||
        (best_failed_ == e.result.failed &&
         (e.result.value < progress_.best_value ||
          (e.result.value == progress_.best_value && e.index < progress_.best_index)));
    if (better) {
      progress_.best_index = e.index;
      progress_.best_value = e.result.value;
      best_failed_ = e.result.failed;
    }
  }

  std::function<void(const Evaluation&, const SearchProgress&)> cb_;
  std::map<int, Evaluation> previous_;
  std::mutex mutex_;
  SearchProgress progress_;
  bool best_failed_ = false;
  int reused_ = 0;
  Clock::time_point start_;
};

}  // namespace

double Parameter::FromUnit(double u) const {
  u = std::clamp(u, 0.0, 1.0);
  double v = scale == Scale::kLog
                 ? std::exp(std::log(lower) + u * (std::log(upper) - std::log(lower)))
                 : lower + u * (upper - lower);
  v = std::clamp(v, lower, upper);
  return integer ? std::round(v) : v;
}

double Parameter::ToUnit(double value) const {
  const double v = std::clamp(value, lower, upper);
  const double u = scale == Scale::kLog
                       ? (std::log(v) - std::log(lower)) / (std::log(upper) - std::log(lower))
                       : (v - lower) / (upper - lower);
  return std::clamp(u, 0.0, 1.0);
}

std::vector<double> SearchSpace::FromUnit(const std::vector<double>& unit) const {
  if (unit.size() != parameters.size()) throw std::invalid_argument("FromUnit: size mismatch");
  std::vector<double> v(unit.size());
  for (size_t i = 0; i < unit.size(); ++i) v[i] = parameters[i].FromUnit(unit[i]);
  return v;
}

std::vector<double> SearchSpace::ToUnit(const std::vector<double>& values) const {
  if (values.size() != parameters.size()) throw std::invalid_argument("ToUnit: size mismatch");
  std::vector<double> u(values.size());
  for (size_t i = 0; i < values.size(); ++i) u[i] = parameters[i].ToUnit(values[i]);
  return u;
}

std::vector<std::string> SearchSpace::Names() const {
  std::vector<std::string> names;
  for (const Parameter& p : parameters) names.push_back(p.name);
  return names;
}

std::vector<std::string> ParameterGroupNames() {
  std::vector<std::string> names;
  for (const Group& g : Groups()) names.push_back(g.alias);
  return names;
}

SearchSpace LoadSearchSpace(const std::string& path, const std::vector<std::string>& groups) {
  std::vector<const Group*> wanted;
  for (const std::string& name : groups) {
    const Group* g = &FindGroup(name);
    if (std::find(wanted.begin(), wanted.end(), g) != wanted.end()) {
      throw std::invalid_argument("parameter group '" + name + "' is given twice");
    }
    wanted.push_back(g);
  }
  if (wanted.empty()) throw std::invalid_argument("no parameter group to tune");
  yaml::MapReader top(path, yaml::LoadFile(path));
  std::map<const Group*, std::vector<Parameter>> read;
  try {
    for (const Group& g : Groups()) {
      if (top.Has(g.key)) read[&g] = ReadGroup(top, g);
    }
  } catch (const YAML::Exception& e) {  // a value of the wrong kind (a map for a number, ...)
    yaml::Fail(path, e.mark, e.msg);
  }
  top.Finish();
  SearchSpace space;
  for (const Group* g : wanted) {
    auto it = read.find(g);
    if (it == read.end()) {
      yaml::Fail(path, top.node().Mark(),
                 std::string(g->key) + ": missing (the bounds of --params " + g->alias + ")");
    }
    space.parameters.insert(space.parameters.end(), it->second.begin(), it->second.end());
  }
  return space;
}

void ApplyParameters(const SearchSpace& space, const std::vector<double>& values,
                     ControllerConfig* config) {
  if (values.size() != space.parameters.size()) {
    throw std::invalid_argument("ApplyParameters: " + std::to_string(values.size()) +
                                " values for " + std::to_string(space.size()) + " parameters");
  }
  for (size_t i = 0; i < values.size(); ++i) {
    int horizon = 0;
    double* f = Field(space.parameters[i].name, config, &horizon);
    if (horizon) {
      config->horizon = static_cast<int>(std::lround(values[i]));
    } else {
      *f = values[i];
    }
  }
}

std::vector<double> ReadParameters(const SearchSpace& space, const ControllerConfig& config) {
  ControllerConfig c = config;
  std::vector<double> v;
  for (const Parameter& p : space.parameters) {
    int horizon = 0;
    double* f = Field(p.name, &c, &horizon);
    v.push_back(horizon ? static_cast<double>(c.horizon) : *f);
  }
  return v;
}

std::vector<std::string> DropUnusedParameters(const ControllerConfig& config, SearchSpace* space) {
  auto unused = [&](const Parameter& p) {
    return config.controller == ControllerKind::kMpc && !config.mpc_longitudinal_error &&
           p.name == "q0";
  };
  std::vector<std::string> dropped;
  std::vector<Parameter> kept;
  for (const Parameter& p : space->parameters) {
    if (unused(p)) {
      dropped.push_back(p.name);
    } else {
      kept.push_back(p);
    }
  }
  space->parameters = std::move(kept);
  return dropped;
}

namespace {

// "" for a method the search knows: grid, random or a derivative-free NLopt algorithm.
std::string CheckMethod(const std::string& method) {
  if (method == "grid" || method == "random") return "";
  const std::string algorithm = NloptAlgorithm(method);
  if (algorithm.empty()) return "'" + method + "' is not grid, random or nlopt:<algorithm>";
  static const std::vector<std::string> kGradient = {"slsqp", "mma", "lbfgs"};
  const bool gradient =
      std::find(kGradient.begin(), kGradient.end(), algorithm) != kGradient.end() ||
      (algorithm.size() > 1 && algorithm[1] == 'D');
  if (gradient) {
    return "'" + method +
           "' needs gradients; use a derivative-free algorithm (bobyqa, cobyla, neldermead, "
           "sbplx, crs2, direct, isres)";
  }
  if (!opt::NloptSolver::IsAlgorithm(algorithm)) {
    return "'" + algorithm + "' is not an NLopt algorithm";
  }
  return "";
}

}  // namespace

const params::Schema<SearchOptions>& SearchOptionsSchema() {
  using O = SearchOptions;
  static const params::Schema<O> s =
      params::Schema<O>("search", "The tuner's search over a space of parameters.")
          .String("method", &O::method,
                  "grid, random or nlopt:<algorithm> (derivative-free: bobyqa, cobyla, "
                  "neldermead, sbplx, crs2, direct, isres, or an NLopt name)",
                  CheckMethod)
          .Integer("budget", &O::budget, 1, 10000000, "evaluations at most")
          .Integer("seed", &O::seed, 0, 9007199254740992.0, "random points and NLopt's choices")
          .Integer("threads", &O::threads, 1, 1024, "for grid and random")
          .Number("initial_step", &O::initial_step, "", params::AboveUpTo(0.0, 1.0),
                  "NLopt's initial step in unit coordinates");
  return s;
}

void ValidateSearchOptions(const SearchSpace& space, const SearchOptions& o) {
  auto fail = [](const std::string& what) { throw std::invalid_argument("tuning: " + what); };
  if (space.size() == 0) fail("the search space has no parameter");
  SearchOptionsSchema().Validate(o);
  if (o.method == "grid" && GridPointsPerAxis(space.size(), o.budget) < 2) {
    fail("method = grid: budget = " + std::to_string(o.budget) +
         " gives fewer than 2 points per axis for " + std::to_string(space.size()) +
         " parameters (needs >= " + std::to_string(1LL << std::min(space.size(), 62)) + ")");
  }
  if (!o.start_unit.empty()) {
    if (static_cast<int>(o.start_unit.size()) != space.size()) {
      fail("start_unit has " + std::to_string(o.start_unit.size()) + " entries for " +
           std::to_string(space.size()) + " parameters");
    }
    for (double u : o.start_unit) {
      if (!(u >= 0.0 && u <= 1.0)) fail("start_unit entries must be in [0, 1]");
    }
  }
}

uint64_t EvaluationSeed(uint64_t seed, int index) {
  // SplitMix64 (Steele et al.), applied twice to mix the two inputs.
  auto mix = [](uint64_t z) {
    z += 0x9e3779b97f4a7c15ULL;
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
  };
  return mix(mix(seed) ^ static_cast<uint64_t>(index));
}

int GridPointsPerAxis(int n, int budget) {
  if (n <= 0) return 0;
  int k = 1;
  auto fits = [&](int kk) {
    double total = 1.0;
    for (int i = 0; i < n; ++i) total *= kk;
    return total <= budget;
  };
  while (fits(k + 1)) ++k;
  return k;
}

std::vector<std::vector<double>> PlannedPoints(const SearchSpace& space, const SearchOptions& o) {
  ValidateSearchOptions(space, o);
  const int n = space.size();
  std::vector<std::vector<double>> points;
  if (o.method == "grid") {
    const int k = GridPointsPerAxis(n, o.budget);
    int total = 1;
    for (int i = 0; i < n; ++i) total *= k;
    for (int idx = 0; idx < total; ++idx) {
      std::vector<double> u(n);
      int rest = idx;
      for (int d = n - 1; d >= 0; --d) {  // the last parameter varies fastest
        u[d] = static_cast<double>(rest % k) / (k - 1);
        rest /= k;
      }
      points.push_back(u);
    }
  } else if (o.method == "random") {
    for (int idx = 0; idx < o.budget; ++idx) {
      uint64_t state = EvaluationSeed(o.seed, idx);
      std::vector<double> u(n);
      for (int d = 0; d < n; ++d) {
        state = EvaluationSeed(state, d);
        u[d] = static_cast<double>(state >> 11) * 0x1.0p-53;  // uniform in [0, 1)
      }
      points.push_back(u);
    }
  } else {
    throw std::invalid_argument("tuning: method = '" + o.method +
                                "' has no points planned in advance (only grid and random)");
  }
  return points;
}

int BestEvaluation(const std::vector<Evaluation>& evaluations) {
  int best = -1;
  for (int i = 0; i < static_cast<int>(evaluations.size()); ++i) {
    const Evaluation& e = evaluations[i];
    if (best < 0) {
      best = i;
      continue;
    }
    const Evaluation& b = evaluations[best];
    if ((b.result.failed && !e.result.failed) ||
        (b.result.failed == e.result.failed &&
         (e.result.value < b.result.value ||
          (e.result.value == b.result.value && e.index < b.index)))) {
      best = i;
    }
  }
  return best;
}

SearchResult RunSearch(
    const SearchSpace& space, const SearchOptions& o, const Objective& objective,
    const std::vector<Evaluation>& previous,
    const std::function<void(const Evaluation&, const SearchProgress&)>& on_evaluation) {
  ValidateSearchOptions(space, o);
  const auto t0 = Clock::now();
  Book book(o, previous, on_evaluation);
  SearchResult result;
  const std::string algorithm = NloptAlgorithm(o.method);
  if (algorithm.empty()) {
    const std::vector<std::vector<double>> points = PlannedPoints(space, o);
    result.evaluations.resize(points.size());
    ParallelFor(static_cast<int>(points.size()), o.threads, [&](int i) {
      result.evaluations[i] = book.Evaluate(space, objective, o.seed, i, points[i]);
    });
  } else {
    // NLopt on the unit cube; one point at a time, numbered in the order asked.
    const int n = space.size();
    opt::NlpProblem p;
    p.x_lower = Eigen::VectorXd::Zero(n);
    p.x_upper = Eigen::VectorXd::Ones(n);
    p.x0 = Eigen::VectorXd::Constant(n, 0.5);
    for (int i = 0; i < static_cast<int>(o.start_unit.size()); ++i) p.x0[i] = o.start_unit[i];
    std::exception_ptr error;
    p.objective = [&](const opt::ConstVectorRef& x, double* f) {
      if (static_cast<int>(result.evaluations.size()) >= o.budget) return false;
      try {
        const std::vector<double> unit(x.data(), x.data() + n);
        const int index = static_cast<int>(result.evaluations.size());
        result.evaluations.push_back(book.Evaluate(space, objective, o.seed, index, unit));
        *f = result.evaluations.back().result.value;
        return true;
      } catch (...) {
        error = std::current_exception();
        return false;
      }
    };
    p.gradient = [](const opt::ConstVectorRef&, opt::VectorRef) { return false; };
    opt::NlpOptions no;
    no.algorithm = algorithm;
    no.max_iterations = o.budget;
    no.tolerance = 1e-6;
    no.seed = static_cast<unsigned>(o.seed & 0xffffffffu);
    no.backend_options.push_back({"initial_step", o.initial_step});
    opt::NloptSolver solver;
    opt::NlpSolution s;
    const opt::Error e = solver.Solve(p, no, &s);
    if (error) std::rethrow_exception(error);
    if (!e.ok()) throw std::invalid_argument("tuning: method = '" + o.method + "': " + e.message);
    // The objective refuses points beyond the budget, which NLopt reports as a forced
    // stop (an evaluation error): say what it was.
    result.message = static_cast<int>(result.evaluations.size()) >= o.budget
                         ? "the budget of " + std::to_string(o.budget) + " evaluations is used"
                         : s.summary.backend_message + " (" + opt::ToString(s.summary.status) + ")";
  }
  result.best = BestEvaluation(result.evaluations);
  result.reused = book.reused();
  result.wall_s = Seconds(t0);
  return result;
}

}  // namespace strnav::vehicle::tuning
