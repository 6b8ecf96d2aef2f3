#include "strnav/common/yaml_reader.h"

#include <map>
#include <stdexcept>
#include <utility>

#include "strnav/common/params.h"
#include "strnav/common/text_lines.h"

namespace strnav::yaml {

std::string Where(const std::string& file, const YAML::Mark& mark) {
  return mark.line >= 0 ? file + ":" + std::to_string(mark.line + 1) : file;
}

void Fail(const std::string& file, const YAML::Mark& mark, const std::string& what) {
  throw std::runtime_error(Where(file, mark) + ": " + what);
}

std::string Shown(const YAML::Node& n) {
  return n.IsScalar() ? n.Scalar() : std::string("(not a scalar)");
}

std::optional<YAML::Node> UnknownKey(const YAML::Node& map,
                                     const std::function<bool(const std::string&)>& known) {
  if (!map.IsMap()) return std::nullopt;
  for (const auto& kv : map) {
    // A key that is not a scalar (a sequence, a mapping, an empty "? :") is never known.
    if (!kv.first.IsScalar() || !known(kv.first.Scalar())) return kv.first;
  }
  return std::nullopt;
}

YAML::Node LoadFile(const std::string& path) {
  YAML::Node root;
  const std::string text = text::ReadFileBytes(path);  // a regular file, at most 512 MiB
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    Fail(path, e.mark, e.msg);
  }
  RejectDuplicateKeys(root, path);
  return root;
}

void RejectDuplicateKeys(const YAML::Node& node, const std::string& file) {
  if (node.IsMap()) {
    std::map<std::string, int> line_of;  // key -> its first line
    for (const auto& kv : node) {
      const std::string key = kv.first.IsScalar() ? kv.first.Scalar() : "";
      if (!key.empty()) {
        if (!line_of.emplace(key, kv.first.Mark().line + 1).second) {
          Fail(file, kv.first.Mark(), key + ": duplicate key");
        }
      }
      RejectDuplicateKeys(kv.second, file);
    }
  } else if (node.IsSequence()) {
    for (const auto& item : node) RejectDuplicateKeys(item, file);
  }
}

MapReader::MapReader(std::string file, YAML::Node node, std::string context)
    : file_(std::move(file)), node_(std::move(node)), context_(std::move(context)) {
  if (node_.IsDefined() && !node_.IsNull() && !node_.IsMap()) {
    Fail(
        file_, node_.Mark(),
        (context_.empty() ? std::string("the document") : context_.substr(0, context_.size() - 1)) +
            ": expected a mapping of keys");
  }
}

bool MapReader::Has(const char* key) const { return node_.IsMap() && node_[key].IsDefined(); }

YAML::Node MapReader::Get(const char* key) {
  used_.insert(key);
  if (!node_.IsMap()) return YAML::Node();
  return node_[key];
}

void MapReader::FailAt(const char* key, const std::string& what) const {
  const YAML::Node n = node_.IsMap() ? node_[key] : YAML::Node();
  Fail(file_, n.IsDefined() ? n.Mark() : node_.Mark(), Name(key) + ": " + what);
}

double MapReader::Number(const char* key, double def, double lo, double hi) {
  const YAML::Node n = Get(key);
  if (!n.IsDefined() || n.IsNull()) return def;
  const std::optional<double> parsed = Convert<double>(n);
  if (!parsed) FailAt(key, "needs a number, got '" + (n.IsScalar() ? n.Scalar() : "?") + "'");
  const double v = *parsed;
  if (!std::isfinite(v)) FailAt(key, "must be finite, got " + n.Scalar());
  if (v < lo || v > hi) {
    FailAt(key, params::Between(lo, hi).Check(v));
  }
  return v;
}

double MapReader::Positive(const char* key, double def, double hi) {
  const double v = Number(key, def, -std::numeric_limits<double>::max(), hi);
  if (!(v > 0.0)) FailAt(key, "must be > 0, got " + params::Shortest(v));
  return v;
}

int MapReader::Integer(const char* key, int def, int lo, int hi) {
  const double v = Number(key, def, lo, hi);
  if (v != std::floor(v)) FailAt(key, "must be an integer");
  return static_cast<int>(v);
}

bool MapReader::Bool(const char* key, bool def) {
  const YAML::Node n = Get(key);
  if (!n.IsDefined() || n.IsNull()) return def;
  const std::optional<bool> b = Convert<bool>(n);
  if (!b) FailAt(key, "needs true or false");
  return *b;
}

std::string MapReader::String(const char* key, const std::string& def,
                              const std::vector<std::string>& allowed) {
  const YAML::Node n = Get(key);
  if (!n.IsDefined() || n.IsNull()) return def;
  if (!n.IsScalar()) FailAt(key, "needs a string");
  const std::string s = n.Scalar();
  if (!allowed.empty()) {
    bool ok = false;
    std::string list;
    for (const auto& a : allowed) {
      ok = ok || a == s;
      list += (list.empty() ? "" : "|") + a;
    }
    if (!ok) FailAt(key, "'" + s + "' is not one of " + list);
  }
  return s;
}

std::vector<double> MapReader::Numbers(const char* key, const std::vector<double>& def, int size) {
  const YAML::Node n = Get(key);
  if (!n.IsDefined() || n.IsNull()) return def;
  if (!n.IsSequence()) FailAt(key, "needs a list of numbers");
  if (size >= 0 && static_cast<int>(n.size()) != size) {
    FailAt(key, "needs " + std::to_string(size) + " numbers, got " + std::to_string(n.size()));
  }
  std::vector<double> out;
  for (const auto& e : n) {
    const std::optional<double> v = Convert<double>(e);
    if (!v) FailAt(key, "needs numbers only");
    if (!std::isfinite(*v)) FailAt(key, "must be finite");
    out.push_back(*v);
  }
  return out;
}

YAML::Node MapReader::Node(const char* key) { return Get(key); }

void MapReader::Finish() const {
  const auto unknown =
      UnknownKey(node_, [this](const std::string& k) { return used_.count(k) > 0; });
  if (unknown) Fail(file_, unknown->Mark(), context_ + Shown(*unknown) + ": unknown key");
}

}  // namespace strnav::yaml
