#include "strnav/optimization/solver_registry.h"

#include <map>
#include <mutex>

#include <fmt/format.h>

#include "strnav/optimization/active_set_qp.h"
#include "strnav/optimization/ipopt_backend.h"
#include "strnav/optimization/nlopt_backend.h"

namespace strnav::opt {
namespace {

// One registry per problem kind; built-ins added when first touched, so that the
// order of static initialization across shared libraries never matters.
template <typename Factory>
class Registry {
 public:
  explicit Registry(std::map<std::string, Factory> builtins) : factories_(std::move(builtins)) {}

  Error Add(const std::string& name, Factory f, bool replace, const char* kind) {
    if (name.empty())
      return {ErrorCode::kInvalidOption, fmt::format("{} backend name is empty", kind)};
    if (!f) {
      return {ErrorCode::kInvalidOption, fmt::format("{} backend '{}': empty factory", kind, name)};
    }
    std::lock_guard<std::mutex> lock(mutex_);
    if (!replace && factories_.count(name)) {
      return {
          ErrorCode::kInvalidOption,
          fmt::format("{} backend '{}' is already registered (pass replace = true)", kind, name)};
    }
    factories_[name] = std::move(f);
    return Error::Ok();
  }

  auto Create(const std::string& name, Error* error, const char* kind) {
    std::lock_guard<std::mutex> lock(mutex_);
    auto it = factories_.find(name);
    if (it == factories_.end()) {
      if (error) {
        *error = {ErrorCode::kUnknownBackend,
                  fmt::format("unknown {} backend '{}' (known: {})", kind, name,
                              fmt::join(NamesLocked(), ", "))};
      }
      return decltype(it->second()){};
    }
    if (error) *error = Error::Ok();
    return it->second();
  }

  std::vector<std::string> Names() {
    std::lock_guard<std::mutex> lock(mutex_);
    return NamesLocked();
  }

 private:
  std::vector<std::string> NamesLocked() const {
    std::vector<std::string> names;
    for (const auto& kv : factories_) names.push_back(kv.first);
    return names;
  }
  std::mutex mutex_;
  std::map<std::string, Factory> factories_;
};

Registry<QpSolverFactory>& Qp() {
  static Registry<QpSolverFactory> r({
      {"active_set", [] { return std::unique_ptr<QpSolver>(new ActiveSetQpSolver); }},
      {"ipopt", [] { return std::unique_ptr<QpSolver>(new IpoptQpSolver); }},
  });
  return r;
}

Registry<NlpSolverFactory>& Nlp() {
  static Registry<NlpSolverFactory> r({
      {"ipopt", [] { return std::unique_ptr<NlpSolver>(new IpoptNlpSolver); }},
      {"nlopt", [] { return std::unique_ptr<NlpSolver>(new NloptSolver); }},
  });
  return r;
}

}  // namespace

Error RegisterQpSolver(const std::string& name, QpSolverFactory f, bool replace) {
  return Qp().Add(name, std::move(f), replace, "QP");
}
Error RegisterNlpSolver(const std::string& name, NlpSolverFactory f, bool replace) {
  return Nlp().Add(name, std::move(f), replace, "NLP");
}
std::unique_ptr<QpSolver> CreateQpSolver(const std::string& name, Error* error) {
  return Qp().Create(name, error, "QP");
}
std::unique_ptr<NlpSolver> CreateNlpSolver(const std::string& name, Error* error) {
  return Nlp().Create(name, error, "NLP");
}
std::vector<std::string> QpSolverNames() { return Qp().Names(); }
std::vector<std::string> NlpSolverNames() { return Nlp().Names(); }

}  // namespace strnav::opt
