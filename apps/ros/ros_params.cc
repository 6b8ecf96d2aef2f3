#include "ros_params.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include <fmt/format.h>

namespace strnav::ros_node {
namespace {

double AsNumber(XmlRpc::XmlRpcValue& v, const std::string& what) {
  if (v.getType() == XmlRpc::XmlRpcValue::TypeInt) return static_cast<int>(v);
  if (v.getType() == XmlRpc::XmlRpcValue::TypeDouble) return static_cast<double>(v);
  throw std::runtime_error(what + ": not a number");
}

std::string Quoted(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + '"';
}

// The numbers of a list given as text ("[[1, 2], [3, 4]]", "1,2 3,4"): roscpp sets a
// `_name:=value` argument of the command line as a string.
std::vector<double> NumbersOfText(const std::string& text, const std::string& what) {
  std::string t = text;
  for (char& c : t) {
    if (c == '[' || c == ']' || c == ',') c = ' ';
  }
  std::vector<double> out;
  std::istringstream in(t);
  std::string token;
  while (in >> token) {
    char* end = nullptr;
    const double d = std::strtod(token.c_str(), &end);
    if (*end != '\0') throw std::runtime_error(what + ": '" + token + "' is not a number");
    out.push_back(d);
  }
  return out;
}

// The numbers of a parameter: a list (of numbers or of lists of numbers) or a text.
std::vector<double> NumbersOf(XmlRpc::XmlRpcValue& v, const std::string& what) {
  if (v.getType() == XmlRpc::XmlRpcValue::TypeString)
    return NumbersOfText(static_cast<std::string>(v), what);
  if (v.getType() != XmlRpc::XmlRpcValue::TypeArray)
    throw std::runtime_error(what + ": not a list");
  std::vector<double> flat;
  for (int k = 0; k < v.size(); ++k) {
    if (v[k].getType() == XmlRpc::XmlRpcValue::TypeArray) {
      for (int j = 0; j < v[k].size(); ++j)
        flat.push_back(AsNumber(v[k][j], fmt::format("{}[{}][{}]", what, k, j)));
    } else {
      flat.push_back(AsNumber(v[k], fmt::format("{}[{}]", what, k)));
    }
  }
  return flat;
}

}  // namespace

std::string ToYaml(const XmlRpc::XmlRpcValue& value) {
  XmlRpc::XmlRpcValue v = value;  // the accessors are not const
  switch (v.getType()) {
    case XmlRpc::XmlRpcValue::TypeBoolean:
      return static_cast<bool>(v) ? "true" : "false";
    case XmlRpc::XmlRpcValue::TypeInt:
      return std::to_string(static_cast<int>(v));
    case XmlRpc::XmlRpcValue::TypeDouble: {
      const double d = v;
      if (std::isnan(d)) return ".nan";
      if (std::isinf(d)) return d > 0 ? ".inf" : "-.inf";
      return fmt::format("{:.17g}", d);
    }
    case XmlRpc::XmlRpcValue::TypeString:
      return Quoted(static_cast<std::string>(v));
    case XmlRpc::XmlRpcValue::TypeArray: {
      std::string out = "[";
      for (int k = 0; k < v.size(); ++k) out += (k ? ", " : "") + ToYaml(v[k]);
      return out + "]";
    }
    case XmlRpc::XmlRpcValue::TypeStruct: {
      std::string out = "{";
      bool first = true;
      for (auto it = v.begin(); it != v.end(); ++it) {
        out += (first ? "" : ", ") + Quoted(it->first) + ": " + ToYaml(it->second);
        first = false;
      }
      return out + "}";
    }
    default:
      throw std::runtime_error("a parameter value of an unsupported type (date or binary)");
  }
}

navigation::NavigatorConfig LoadNavigatorParams(const ros::NodeHandle& pnh) {
  const params::Schema<navigation::NavigatorConfig>& schema = navigation::NavigatorConfigSchema();
  navigation::NavigatorConfig c;
  std::string file;
  if (pnh.getParam("config", file) && !file.empty()) c = schema.Load(file, c);
  XmlRpc::XmlRpcValue ns;
  if (pnh.getParam("navigator", ns)) {
    if (ns.getType() != XmlRpc::XmlRpcValue::TypeStruct)
      throw std::runtime_error(pnh.resolveName("navigator") + ": must be a mapping of keys");
    c = schema.Parse(ToYaml(ns), "parameter " + pnh.resolveName("navigator"), c);
  }
  schema.Validate(c);
  return c;
}

double NumberParam(const ros::NodeHandle& pnh, const std::string& name, double fallback, double lo,
                   double hi, const char* unit) {
  XmlRpc::XmlRpcValue v;
  if (!pnh.getParam(name, v)) return fallback;
  const std::string what = "parameter " + pnh.resolveName(name);
  const double d = AsNumber(v, what);
  if (!(d >= lo && d <= hi))
    throw std::runtime_error(fmt::format("{}: {} {} outside [{}, {}]", what, d, unit, lo, hi));
  return d;
}

std::vector<Eigen::Vector2d> PointListParam(const ros::NodeHandle& pnh, const std::string& name) {
  XmlRpc::XmlRpcValue v;
  std::vector<Eigen::Vector2d> out;
  if (!pnh.getParam(name, v)) return out;
  const std::string what = "parameter " + pnh.resolveName(name);
  const std::vector<double> flat = NumbersOf(v, what);
  if (flat.size() % 2 != 0 || flat.size() > 20000)
    throw std::runtime_error(what +
                             ": [x, y] points (an even count of numbers, at most 10000 "
                             "points)");
  for (size_t k = 0; k < flat.size(); k += 2) {
    if (!(std::abs(flat[k]) <= 1e6 && std::abs(flat[k + 1]) <= 1e6))
      throw std::runtime_error(
          fmt::format("{}: point {}: not finite or beyond 1e6 m", what, k / 2));
    out.emplace_back(flat[k], flat[k + 1]);
  }
  return out;
}

std::optional<vehicle::Pose2> PoseParam(const ros::NodeHandle& pnh, const std::string& name) {
  XmlRpc::XmlRpcValue v;
  if (!pnh.getParam(name, v)) return std::nullopt;
  const std::string what = "parameter " + pnh.resolveName(name);
  const std::vector<double> p = NumbersOf(v, what);
  if (p.size() != 3) throw std::runtime_error(what + ": must be [x, y, yaw] (m, m, rad)");
  if (!(std::abs(p[0]) <= 1e6 && std::abs(p[1]) <= 1e6 && std::abs(p[2]) <= 100.0))
    throw std::runtime_error(what + ": x, y within 1e6 m and yaw within 100 rad");
  return vehicle::Pose2{p[0], p[1], p[2]};
}

}  // namespace strnav::ros_node
