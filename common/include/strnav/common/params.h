// The one config mechanism of strnav: an options struct is declared once more, as a
// Schema (each key's name, unit, range and one line of help, the default being the
// struct's own), and its YAML reading, writing, validation and description all come
// from that declaration:
//
//   const params::Schema<MyOptions>& MyOptionsSchema() {
//     static const auto s = params::Schema<MyOptions>("my", "what these options are for")
//         .Number("gain", &MyOptions::gain, "1/s", params::AtLeast(0.0), "the loop gain")
//         .Integer("steps", &MyOptions::steps, 1, 100, "iterations per call")
//         .Enum("mode", &MyOptions::mode, {{Mode::kFast, "fast"}, {Mode::kExact, "exact"}},
//               "how to solve");
//     return s;
//   }
//   Validate(options)          // std::invalid_argument "my: gain: -1 is not >= 0"
//   Load(path, defaults)       // std::runtime_error "file.yaml:3: gain: -1 is not >= 0"
//   Yaml(options)              // every key, loadable again
//   Describe()                 // a Markdown table of every key (`strnav config describe`)
//
// Validate and Load apply the same rule to a key (its range, its choices, the rules
// added with Rule), so they accept and reject the same values. Unknown keys, values of
// the wrong type, NaN and infinities are errors; keys not given keep the defaults.
#pragma once

#include <array>
#include <cmath>
#include <cstddef>
#include <functional>
#include <initializer_list>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

namespace strnav::params {

/// The allowed interval of a number: [lo, hi], either end open or unbounded.
/// The shortest text that reads back as the same double (".inf", "-.inf", ".nan" as in
/// YAML): for messages and written configs.
std::string Shortest(double v);

struct Range {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool lo_open = false, hi_open = false;
  /// "" when v is inside; else what is wrong ("-1 is not >= 0"). NaN is never inside.
  std::string Check(double v) const;
  std::string Text() const;  ///< "[0, 10]", "> 0", ">= 0", "any"
};
inline Range Between(double lo, double hi) { return {lo, hi, false, false}; }
inline Range AtLeast(double lo) {
  return {lo, std::numeric_limits<double>::infinity(), false, false};
}
inline Range Above(double lo) { return {lo, std::numeric_limits<double>::infinity(), true, false}; }
/// (lo, hi]: above lo, at most hi.
inline Range AboveUpTo(double lo, double hi) { return {lo, hi, true, false}; }
inline Range Any() { return {}; }

/// The names of an enum's values, as they are written in YAML.
template <typename E>
using EnumNames = std::vector<std::pair<E, const char*>>;

/// The name of `value` in `names` (nullptr when it has none).
template <typename E>
const char* NameOf(const EnumNames<E>& names, E value) {
  for (const auto& [v, n] : names)
    if (v == value) return n;
  return nullptr;
}
/// The value named `name`; throws std::invalid_argument listing the names otherwise.
template <typename E>
E ValueOf(const EnumNames<E>& names, const std::string& name, const std::string& what) {
  std::string all;
  for (const auto& [v, n] : names) {
    if (name == n) return v;
    all += (all.empty() ? "" : "|") + std::string(n);
  }
  throw std::invalid_argument(what + ": '" + name + "' is not one of " + all);
}

/// The type-erased core: the keys of one options struct and what can be done with them.
/// Use it through Schema<T>.
class SchemaBase {
 public:
  enum class Kind { kNumber, kInteger, kBool, kString, kEnum, kNumbers, kNested };
  struct Key {
    std::string name, unit, help;
    Kind kind = Kind::kNumber;
    Range range;                       // numbers, integers and each entry of a list
    std::vector<std::string> choices;  // enums
    size_t count = 0;                  // kNumbers: the list's length
    const SchemaBase* nested = nullptr;
    // Accessors on the struct (void*: a T*).
    std::function<double(const void*, size_t)> get_number;
    std::function<void(void*, size_t, double)> set_number;
    std::function<std::string(const void*)> get_text;  // strings, enums, bools
    std::function<void(void*, const std::string&)> set_text;
    std::function<void*(void*)> nested_of;
    std::function<const void*(const void*)> nested_of_const;
    std::function<std::string(const std::string&)> check_text;  // strings: "" when valid
    // Integers: whether a value fits the field's type (set_number needs one that does).
    std::function<bool(double)> fits;
  };

  SchemaBase(std::string name, std::string summary);
  virtual ~SchemaBase() = default;
  const std::string& name() const { return name_; }
  const std::string& summary() const { return summary_; }
  const std::vector<Key>& keys() const { return keys_; }

  /// The first violation of `obj`'s values, as "key: what" ("" when valid).
  std::string Violation(const void* obj) const;
  /// Reads the keys of the YAML mapping in `path` (or of its `section`, a top-level
  /// key, when given) into obj: std::runtime_error "path:line: key: what".
  void ReadFile(const std::string& path, void* obj, const std::string& section = "") const;
  /// Reads the keys of a YAML text (`origin` names it in messages).
  void ReadText(const std::string& text, const std::string& origin, void* obj) const;
  /// The keys and their values as YAML, one per line (nested structs as mappings).
  std::string ToYaml(const void* obj, int indent = 0) const;
  /// A Markdown table of the keys under the heading `title` (the name when empty): key,
  /// type, unit, default (from `defaults`), allowed, meaning; nested structs follow as
  /// their own tables, titled by their path ("profile.plant").
  std::string Describe(const void* defaults, const std::string& title = "") const;

 protected:
  void Add(Key key) { keys_.push_back(std::move(key)); }
  void AddRule(std::function<std::string(const void*)> rule) { rules_.push_back(std::move(rule)); }

 private:
  std::string name_, summary_;
  std::vector<Key> keys_;
  std::vector<std::function<std::string(const void*)>> rules_;
};

template <typename T>
class Schema : public SchemaBase {
 public:
  Schema(std::string name, std::string summary) : SchemaBase(std::move(name), std::move(summary)) {}

  Schema& Number(const char* key, double T::*field, const char* unit, Range range,
                 const char* help) {
    Key k = Base(key, unit, help, Kind::kNumber);
    k.range = range;
    k.count = 1;
    k.get_number = [field](const void* o, size_t) { return static_cast<const T*>(o)->*field; };
    k.set_number = [field](void* o, size_t, double v) { static_cast<T*>(o)->*field = v; };
    Add(std::move(k));
    return *this;
  }
  /// A number held in a nested member: `ref(t)` returns the double it is, e.g.
  /// [](Profile& p) -> double& { return p.plant.actuators.steer_tau_s; }.
  template <typename F>
  Schema& NumberAt(const char* key, F ref, const char* unit, Range range, const char* help) {
    Key k = Base(key, unit, help, Kind::kNumber);
    k.range = range;
    k.count = 1;
    k.get_number = [ref](const void* o, size_t) {
      return ref(*const_cast<T*>(static_cast<const T*>(o)));
    };
    k.set_number = [ref](void* o, size_t, double v) { ref(*static_cast<T*>(o)) = v; };
    Add(std::move(k));
    return *this;
  }
  /// An integer of any integral type in [lo, hi] (which must fit the type).
  template <typename I, typename = std::enable_if_t<std::is_integral_v<I>>>
  Schema& Integer(const char* key, I T::*field, double lo, double hi, const char* help) {
    Key k = Base(key, "", help, Kind::kInteger);
    k.range = Between(lo, hi);
    k.count = 1;
    k.get_number = [field](const void* o, size_t) {
      return static_cast<double>(static_cast<const T*>(o)->*field);
    };
    k.set_number = [field](void* o, size_t, double v) {
      static_cast<T*>(o)->*field = static_cast<I>(v);
    };
    k.fits = [](double v) {
      return v == std::floor(v) && v >= static_cast<double>(std::numeric_limits<I>::lowest()) &&
             v <= static_cast<double>(std::numeric_limits<I>::max());
    };
    Add(std::move(k));
    return *this;
  }
  Schema& Bool(const char* key, bool T::*field, const char* help) {
    Key k = Base(key, "", help, Kind::kBool);
    k.get_text = [field](const void* o) {
      return std::string(static_cast<const T*>(o)->*field ? "true" : "false");
    };
    k.set_text = [field](void* o, const std::string& v) {
      static_cast<T*>(o)->*field = v == "true";
    };
    Add(std::move(k));
    return *this;
  }
  /// A free string; `check` (optional) returns "" for a valid one, else what is wrong.
  Schema& String(const char* key, std::string T::*field, const char* help,
                 std::function<std::string(const std::string&)> check = {}) {
    Key k = Base(key, "", help, Kind::kString);
    k.get_text = [field](const void* o) { return static_cast<const T*>(o)->*field; };
    k.set_text = [field](void* o, const std::string& v) { static_cast<T*>(o)->*field = v; };
    k.check_text = std::move(check);
    Add(std::move(k));
    return *this;
  }
  template <typename E>
  Schema& Enum(const char* key, E T::*field, EnumNames<E> names, const char* help) {
    Key k = Base(key, "", help, Kind::kEnum);
    for (const auto& [v, n] : names) k.choices.emplace_back(n);
    k.get_text = [field, names](const void* o) {
      const char* n = NameOf(names, static_cast<const T*>(o)->*field);
      return std::string(n ? n : "");
    };
    k.set_text = [field, names, name = std::string(key)](void* o, const std::string& v) {
      static_cast<T*>(o)->*field = ValueOf(names, v, name);
    };
    Add(std::move(k));
    return *this;
  }
  template <size_t N>
  Schema& Numbers(const char* key, std::array<double, N> T::*field, const char* unit, Range each,
                  const char* help) {
    Key k = Base(key, unit, help, Kind::kNumbers);
    k.range = each;
    k.count = N;
    k.get_number = [field](const void* o, size_t i) {
      return (static_cast<const T*>(o)->*field)[i];
    };
    k.set_number = [field](void* o, size_t i, double v) { (static_cast<T*>(o)->*field)[i] = v; };
    Add(std::move(k));
    return *this;
  }
  /// A nested options struct, read from a mapping under `key`. `sub` must outlive this.
  template <typename S>
  Schema& Nested(const char* key, S T::*field, const Schema<S>& sub, const char* help) {
    Key k = Base(key, "", help, Kind::kNested);
    k.nested = &sub;
    k.nested_of = [field](void* o) -> void* { return &(static_cast<T*>(o)->*field); };
    k.nested_of_const = [field](const void* o) -> const void* {
      return &(static_cast<const T*>(o)->*field);
    };
    Add(std::move(k));
    return *this;
  }
  /// A rule over several keys: `rule` returns "" when it holds, else "key: what".
  Schema& Rule(std::function<std::string(const T&)> rule) {
    AddRule([rule](const void* o) { return rule(*static_cast<const T*>(o)); });
    return *this;
  }

  /// Throws std::invalid_argument("NAME: key: what") for the first invalid value.
  void Validate(const T& value) const {
    const std::string v = Violation(&value);
    if (!v.empty()) throw std::invalid_argument(name() + ": " + v);
  }
  /// `base` with the keys of the YAML file `path` (or of its top-level `section`).
  T Load(const std::string& path, T base = T(), const std::string& section = "") const {
    ReadFile(path, &base, section);
    return base;
  }
  T Parse(const std::string& text, const std::string& origin, T base = T()) const {
    ReadText(text, origin, &base);
    return base;
  }
  std::string Yaml(const T& value) const { return ToYaml(&value); }
  std::string Describe() const {
    const T defaults{};
    return SchemaBase::Describe(&defaults);
  }

 private:
  static Key Base(const char* key, const char* unit, const char* help, Kind kind) {
    Key k;
    k.name = key;
    k.unit = unit;
    k.help = help;
    k.kind = kind;
    return k;
  }
};

}  // namespace strnav::params
