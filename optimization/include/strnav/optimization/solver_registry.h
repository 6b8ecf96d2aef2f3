// Backends chosen by name. The built-in ones are registered on first use:
//   QP:  "active_set" (ActiveSetQpSolver), "ipopt" (IpoptQpSolver)
//   NLP: "ipopt" (IpoptNlpSolver), "nlopt" (NloptSolver)
// A user adds a backend without touching any formulation:
//
//   strnav::opt::RegisterQpSolver("my_qp", [] { return std::make_unique<MyQp>(); });
//   auto solver = strnav::opt::CreateQpSolver("my_qp");   // ... or from YAML `solver:`
//
// Registration and creation are thread-safe; the created solvers are not shared.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "strnav/optimization/nlp_problem.h"
#include "strnav/optimization/qp_problem.h"

namespace strnav::opt {

using QpSolverFactory = std::function<std::unique_ptr<QpSolver>()>;
using NlpSolverFactory = std::function<std::unique_ptr<NlpSolver>()>;

/// Adds (or, with replace = true, replaces) a backend. Error kInvalidOption for an
/// empty name, an empty factory, or a name already taken without replace.
Error RegisterQpSolver(const std::string& name, QpSolverFactory factory, bool replace = false);
Error RegisterNlpSolver(const std::string& name, NlpSolverFactory factory, bool replace = false);

/// A new solver, or nullptr with `error` (kUnknownBackend listing the known names).
std::unique_ptr<QpSolver> CreateQpSolver(const std::string& name, Error* error = nullptr);
std::unique_ptr<NlpSolver> CreateNlpSolver(const std::string& name, Error* error = nullptr);

/// Registered names, sorted.
std::vector<std::string> QpSolverNames();
std::vector<std::string> NlpSolverNames();

}  // namespace strnav::opt
