#include "strnav/common/params.h"

#include <charconv>
#include <cmath>
#include <set>
#include <sstream>

#include "strnav/common/params_yaml.h"
#include "strnav/common/yaml_reader.h"

namespace strnav::params {

std::string Shortest(double v) {
  if (std::isinf(v)) return v > 0 ? ".inf" : "-.inf";
  if (std::isnan(v)) return ".nan";
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof(buf), v);
  return std::string(buf, r.ptr);
}

namespace {

const char* KindName(SchemaBase::Kind k) {
  switch (k) {
    case SchemaBase::Kind::kNumber:
      return "number";
    case SchemaBase::Kind::kInteger:
      return "integer";
    case SchemaBase::Kind::kBool:
      return "bool";
    case SchemaBase::Kind::kString:
      return "string";
    case SchemaBase::Kind::kEnum:
      return "enum";
    case SchemaBase::Kind::kNumbers:
      return "list";
    case SchemaBase::Kind::kNested:
      return "mapping";
  }
  return "?";
}

// "" when the value of key k in obj is valid.
std::string KeyViolation(const SchemaBase::Key& k, const void* obj) {
  switch (k.kind) {
    case SchemaBase::Kind::kNumber:
    case SchemaBase::Kind::kInteger:
    case SchemaBase::Kind::kNumbers:
      for (size_t i = 0; i < k.count; ++i) {
        const std::string why = k.range.Check(k.get_number(obj, i));
        if (!why.empty()) {
          return k.count > 1 ? "entry " + std::to_string(i) + ": " + why : why;
        }
      }
      return "";
    case SchemaBase::Kind::kEnum: {
      if (!k.get_text(obj).empty()) return "";
      std::string all;
      for (const std::string& c : k.choices) all += (all.empty() ? "" : "|") + c;
      return "not one of " + all;
    }
    case SchemaBase::Kind::kString:
      return k.check_text ? k.check_text(k.get_text(obj)) : "";
    case SchemaBase::Kind::kBool:
      return "";
    case SchemaBase::Kind::kNested:
      return k.nested->Violation(k.nested_of_const(obj));
  }
  return "";
}

// Reads the mapping `node` into obj (keys of `schema`); `context` prefixes key names.
void ReadMapping(const SchemaBase& schema, const YAML::Node& node, const std::string& file,
                 const std::string& context, void* obj) {
  if (!node.IsMap()) {
    yaml::Fail(
        file, node.Mark(),
        (context.empty() ? std::string("the file") : context) + ": expected a mapping of keys");
  }
  std::set<std::string> seen;
  for (auto it = node.begin(); it != node.end(); ++it) {
    const YAML::Node key_node = it->first, value = it->second;
    const std::string name = key_node.as<std::string>();
    const std::string shown = context + name;
    const YAML::Mark mark = key_node.Mark();
    auto fail = [&](const std::string& what) { yaml::Fail(file, mark, shown + ": " + what); };
    if (!seen.insert(name).second) fail("duplicate key");
    const SchemaBase::Key* key = nullptr;
    for (const SchemaBase::Key& k : schema.keys())
      if (k.name == name) key = &k;
    if (!key) fail("unknown key");
    const SchemaBase::Key& k = *key;
    auto number = [&](const YAML::Node& n) {
      if (!n.IsScalar())
        fail("expected a number, got a " + std::string(n.IsMap() ? "mapping" : "list"));
      const auto v = yaml::Convert<double>(n);
      if (!v) fail("'" + yaml::Shown(n) + "' is not a number");
      if (!std::isfinite(*v)) fail(Shortest(*v) + " is not a finite number");
      return *v;
    };
    switch (k.kind) {
      case SchemaBase::Kind::kNumber:
        k.set_number(obj, 0, number(value));
        break;
      case SchemaBase::Kind::kInteger: {
        const double v = number(value);
        if (v != std::floor(v)) fail(yaml::Shown(value) + " is not an integer");
        const std::string why = k.range.Check(v);
        if (!why.empty()) fail(why);  // before the cast: 1e300 does not fit an int
        if (k.fits && !k.fits(v)) fail(yaml::Shown(value) + " does not fit the field");
        k.set_number(obj, 0, v);
        break;
      }
      case SchemaBase::Kind::kNumbers: {
        if (!value.IsSequence() || value.size() != k.count) {
          fail("expected a list of " + std::to_string(k.count) + " numbers");
        }
        for (size_t i = 0; i < k.count; ++i) k.set_number(obj, i, number(value[i]));
        break;
      }
      case SchemaBase::Kind::kBool: {
        const std::string s = value.IsScalar() ? value.Scalar() : "";
        if (s != "true" && s != "false")
          fail("expected true or false, got '" + yaml::Shown(value) + "'");
        k.set_text(obj, s);
        break;
      }
      case SchemaBase::Kind::kString:
        if (!value.IsScalar()) fail("expected a string");
        k.set_text(obj, value.Scalar());
        break;
      case SchemaBase::Kind::kEnum: {
        if (!value.IsScalar()) fail("expected one of the names");
        bool ok = false;
        std::string all;
        for (const std::string& c : k.choices) {
          ok = ok || c == value.Scalar();
          all += (all.empty() ? "" : "|") + c;
        }
        if (!ok) fail("'" + value.Scalar() + "' is not one of " + all);
        k.set_text(obj, value.Scalar());
        break;
      }
      case SchemaBase::Kind::kNested:
        if (!value.IsMap()) fail("expected a mapping");
        ReadMapping(*k.nested, value, file, shown + ".", k.nested_of(obj));
        break;
    }
    const std::string why = KeyViolation(k, obj);
    if (!why.empty()) fail(why);
  }
  // Rules over several keys, on the whole struct.
  const std::string why = schema.Violation(obj);
  if (!why.empty()) yaml::Fail(file, node.Mark(), context + why);
}

}  // namespace

void ReadNode(const SchemaBase& schema, const YAML::Node& node, const std::string& file,
              const std::string& context, void* obj) {
  ReadMapping(schema, node, file, context, obj);
}

std::string Range::Check(double v) const {
  const std::string s = Shortest(v);
  if (std::isnan(v)) return "nan is not a number";
  if (lo_open ? !(v > lo) : !(v >= lo))
    return s + " is not " + (lo_open ? "> " : ">= ") + Shortest(lo);
  if (hi_open ? !(v < hi) : !(v <= hi))
    return s + " is not " + (hi_open ? "< " : "<= ") + Shortest(hi);
  if (std::isinf(v)) return s + " is not finite";
  return "";
}

std::string Range::Text() const {
  const bool has_lo = std::isfinite(lo), has_hi = std::isfinite(hi);
  if (has_lo && has_hi) {
    return std::string(lo_open ? "(" : "[") + Shortest(lo) + ", " + Shortest(hi) +
           (hi_open ? ")" : "]");
  }
  if (has_lo) return std::string(lo_open ? "> " : ">= ") + Shortest(lo);
  if (has_hi) return std::string(hi_open ? "< " : "<= ") + Shortest(hi);
  return "finite";
}

SchemaBase::SchemaBase(std::string name, std::string summary)
    : name_(std::move(name)), summary_(std::move(summary)) {}

std::string SchemaBase::Violation(const void* obj) const {
  for (const Key& k : keys_) {
    const std::string why = KeyViolation(k, obj);
    if (!why.empty()) return k.name + (k.kind == Kind::kNested ? "." : ": ") + why;
  }
  for (const auto& rule : rules_) {
    const std::string why = rule(obj);
    if (!why.empty()) return why;
  }
  return "";
}

namespace {
// ReadMapping with yaml-cpp's own errors (a value of the wrong kind) naming the file too.
void ReadNamed(const SchemaBase& schema, const YAML::Node& node, const std::string& origin,
               const std::string& prefix, void* obj) {
  try {
    ReadMapping(schema, node, origin, prefix, obj);
  } catch (const YAML::Exception& e) {
    yaml::Fail(origin, e.mark, e.msg);
  }
}
}  // namespace

void SchemaBase::ReadFile(const std::string& path, void* obj, const std::string& section) const {
  const YAML::Node root = yaml::LoadFile(path);
  if (section.empty()) {
    if (root.IsNull()) {  // an empty file: the defaults, checked as any file is
      const std::string why = Violation(obj);
      if (!why.empty()) throw std::runtime_error(path + ": " + why);
      return;
    }
    return ReadNamed(*this, root, path, "", obj);
  }
  if (!root.IsMap() || !root[section]) {
    yaml::Fail(path, root.Mark(), section + ": missing");
  }
  ReadNamed(*this, root[section], path, section + ".", obj);
}

void SchemaBase::ReadText(const std::string& text, const std::string& origin, void* obj) const {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    yaml::Fail(origin, e.mark, e.msg);
  }
  yaml::RejectDuplicateKeys(root, origin);
  if (root.IsNull()) {
    const std::string why = Violation(obj);
    if (!why.empty()) throw std::runtime_error(origin + ": " + why);
    return;
  }
  ReadNamed(*this, root, origin, "", obj);
}

std::string SchemaBase::ToYaml(const void* obj, int indent) const {
  std::ostringstream o;
  const std::string pad(static_cast<size_t>(indent), ' ');
  for (const Key& k : keys_) {
    o << pad << k.name << ":";
    switch (k.kind) {
      case Kind::kNumber:
      case Kind::kInteger:
        o << ' ' << Shortest(k.get_number(obj, 0)) << '\n';
        break;
      case Kind::kNumbers:
        o << " [";
        for (size_t i = 0; i < k.count; ++i) o << (i ? ", " : "") << Shortest(k.get_number(obj, i));
        o << "]\n";
        break;
      case Kind::kBool:
      case Kind::kEnum:
        o << ' ' << k.get_text(obj) << '\n';
        break;
      case Kind::kString: {
        const std::string s = k.get_text(obj);
        o << " \"";
        for (char c : s) {
          if (c == '\n') {
            o << "\\n";
          } else {
            o << (c == '"' || c == '\\' ? "\\" : "") << c;
          }
        }
        o << "\"\n";
        break;
      }
      case Kind::kNested:
        o << '\n' << k.nested->ToYaml(k.nested_of_const(obj), indent + 2);
        break;
    }
  }
  return o.str();
}

std::string SchemaBase::Describe(const void* defaults, const std::string& title) const {
  std::ostringstream o;
  const std::string heading = title.empty() ? name_ : title;
  o << "## " << heading << "\n\n"
    << summary_ << "\n\n"
    << "| key | type | unit | default | allowed | meaning |\n|---|---|---|---|---|---|\n";
  std::vector<const Key*> nested;
  for (const Key& k : keys_) {
    std::string def, allowed;
    switch (k.kind) {
      case Kind::kNumber:
      case Kind::kInteger:
        def = Shortest(k.get_number(defaults, 0));
        allowed = k.range.Text();
        break;
      case Kind::kNumbers:
        def = "[";
        for (size_t i = 0; i < k.count; ++i)
          def += (i ? ", " : "") + Shortest(k.get_number(defaults, i));
        def += "]";
        allowed = std::to_string(k.count) + " x " + k.range.Text();
        break;
      case Kind::kBool:
        def = k.get_text(defaults);
        allowed = "true, false";
        break;
      case Kind::kEnum:
        def = k.get_text(defaults);
        for (const std::string& c : k.choices) allowed += (allowed.empty() ? "" : ", ") + c;
        break;
      case Kind::kString:
        def = "\"" + k.get_text(defaults) + "\"";
        allowed = "a name";
        break;
      case Kind::kNested:
        def = "see below";
        allowed = "a mapping";
        nested.push_back(&k);
        break;
    }
    std::string help;  // a '|' would end the table's cell
    for (char c : k.help) help += c == '|' ? std::string("\\|") : std::string(1, c);
    o << "| `" << k.name << "` | " << KindName(k.kind) << " | " << k.unit << " | " << def << " | "
      << allowed << " | " << help << " |\n";
  }
  for (const Key* k : nested) {
    o << '\n' << k->nested->Describe(k->nested_of_const(defaults), heading + "." + k->name);
  }
  return o.str();
}

}  // namespace strnav::params
