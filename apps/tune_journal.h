// The journal of `strnav tune` (DIR/evaluations.jsonl): one JSON record per
// evaluation, appended as each finishes, read back by --resume and --collect.
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "strnav/vehicle/tuning.h"

namespace strnav::app {

/// One journal record of evaluation `e` of `space`.
nlohmann::json EvaluationJson(const vehicle::tuning::SearchSpace& space,
                              const vehicle::tuning::Evaluation& e);

/// The evaluation of one record. Throws std::exception naming the field for a missing
/// or mistyped field and for values out of range (an objective outside [0, 1e6], an
/// index or seed that is not a JSON integer within the range of its type, a unit
/// coordinate outside [0, 1], a non-finite parameter or wall_s).
vehicle::tuning::Evaluation EvaluationFromJson(const nlohmann::json& j);

/// Reads a journal. A last line cut short by an interruption is dropped (with a note)
/// and the file rewritten without it; any other bad line is an InputError naming
/// `path:line`.
std::vector<vehicle::tuning::Evaluation> ReadEvaluations(const std::string& path);

}  // namespace strnav::app
