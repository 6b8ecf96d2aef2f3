#include "tune_journal.h"

#include <cmath>
#include <fstream>
#include <limits>
#include <stdexcept>

#include <fmt/format.h>

#include "output.h"
#include "strnav/common/text_lines.h"

namespace strnav::app {

namespace tn = vehicle::tuning;
using nlohmann::json;

namespace {

// A record whose values are out of range (not a truncated line).
struct BadRecord : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Field `key` of a record as an integer within [0, max of T]: a JSON integer (a number
// with a fraction or an exponent, 1e300 for one, is refused: converting it could overflow).
template <typename T>
T CountField(const json& j, const char* key) {
  const json& v = j.at(key);
  const uint64_t max = std::numeric_limits<T>::max();
  bool fits = false;
  if (v.is_number_unsigned()) {
    fits = v.get<uint64_t>() <= max;
  } else if (v.is_number_integer()) {
    fits = v.get<int64_t>() >= 0 && static_cast<uint64_t>(v.get<int64_t>()) <= max;
  }
  if (!fits)
    throw BadRecord(fmt::format("{} {} is not an integer within [0, {}]", key, v.dump(), max));
  return v.get<T>();
}

}  // namespace

json EvaluationJson(const tn::SearchSpace& space, const tn::Evaluation& e) {
  json params;
  for (int i = 0; i < space.size(); ++i) params[space.parameters[i].name] = e.values[i];
  return {
      {"index", e.index},          {"unit", e.unit},     {"values", e.values},
      {"params", params},          {"seed", e.seed},     {"objective", e.result.value},
      {"failed", e.result.failed}, {"wall_s", e.wall_s}, {"detail", json::parse(e.result.detail)}};
}

tn::Evaluation EvaluationFromJson(const json& j) {
  tn::Evaluation e;
  e.index = CountField<int>(j, "index");
  e.unit = j.at("unit").get<std::vector<double>>();
  e.values = j.at("values").get<std::vector<double>>();
  e.seed = CountField<uint64_t>(j, "seed");
  e.result.value = j.at("objective").get<double>();
  e.result.failed = j.at("failed").get<bool>();
  e.result.detail = j.at("detail").dump();
  e.wall_s = j.at("wall_s").get<double>();
  // The objective is an RMSE plus non-negative penalties (m): a record outside [0, 1e6]
  // would become the best point of a resumed search.
  if (!std::isfinite(e.result.value) || e.result.value < 0.0 || e.result.value > 1e6) {
    throw BadRecord(fmt::format("objective {} is not within [0, 1e6]", e.result.value));
  }
  for (const double u : e.unit) {
    if (!(u >= 0.0 && u <= 1.0)) throw BadRecord("a unit coordinate is not within [0, 1]");
  }
  for (const double v : e.values) {
    if (!std::isfinite(v)) throw BadRecord("a parameter value is not finite");
  }
  if (!std::isfinite(e.wall_s) || e.wall_s < 0.0) throw BadRecord("wall_s is not >= 0");
  return e;
}

// Reads DIR/evaluations.jsonl. A last line cut short by an interruption is dropped
// (with a note) and the file rewritten without it; any other bad line is an error.
std::vector<tn::Evaluation> ReadEvaluations(const std::string& path) {
  AsInputError([&] { text::RequireRegularFile(path); });
  std::ifstream in(path);
  if (!in) throw InputError(path + ": cannot open");
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  std::vector<tn::Evaluation> out;
  std::string kept;
  for (size_t i = 0; i < lines.size(); ++i) {
    if (lines[i].empty()) continue;
    try {
      out.push_back(EvaluationFromJson(json::parse(lines[i])));
      kept += lines[i] + "\n";
    } catch (const BadRecord& e) {
      throw InputError(fmt::format("{}:{}: {}", path, i + 1, e.what()));
    } catch (const std::exception& e) {
      if (i + 1 == lines.size()) {
        fmt::print("note: {}:{}: dropping a truncated last record (an interrupted write)\n", path,
                   i + 1);
        WriteFileAtomic(path, kept);
        break;
      }
      throw InputError(fmt::format("{}:{}: not an evaluation record: {}", path, i + 1, e.what()));
    }
  }
  return out;
}

}  // namespace strnav::app
