#include "ros_wire.h"

#include <cmath>
#include <cstring>
#include <map>
#include <stdexcept>

#include <fmt/format.h>
#include <sensor_msgs/PointField.h>

#include "strnav/planning/map_io.h"

namespace strnav::ros_node {

geometry_msgs::Quaternion YawQuaternion(double yaw) {
  geometry_msgs::Quaternion q;
  q.z = std::sin(0.5 * yaw);
  q.w = std::cos(0.5 * yaw);
  return q;
}

namespace {

using Eigen::Vector2d;

double YawOf(const geometry_msgs::Quaternion& q) {
  return std::atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z));
}

void Finite(double v, const char* what) {
  if (!std::isfinite(v)) throw std::runtime_error(std::string(what) + ": not a finite number");
}

std::string Num(double v) { return fmt::format("{:.17g}", v); }

diagnostic_msgs::KeyValue Kv(const std::string& k, const std::string& v) {
  diagnostic_msgs::KeyValue kv;
  kv.key = k;
  kv.value = v;
  return kv;
}

// The values of a status by key, and typed reads that name the key on error.
struct Values {
  std::map<std::string, std::string> v;
  explicit Values(const diagnostic_msgs::DiagnosticStatus& s) {
    for (const auto& kv : s.values) v[kv.key] = kv.value;
  }
  const std::string& Text(const std::string& k) const {
    const auto it = v.find(k);
    if (it == v.end()) throw std::runtime_error("tick record: no key '" + k + "'");
    return it->second;
  }
  double Number(const std::string& k) const {
    const std::string& s = Text(k);
    char* end = nullptr;
    const double d = std::strtod(s.c_str(), &end);
    if (s.empty() || *end != '\0' || !std::isfinite(d))
      throw std::runtime_error("tick record: " + k + ": '" + s + "' is not a finite number");
    return d;
  }
  long Integer(const std::string& k) const {
    const double d = Number(k);
    if (d != std::floor(d) || std::abs(d) > 1e15)
      throw std::runtime_error("tick record: " + k + ": not an integer");
    return static_cast<long>(d);
  }
};

}  // namespace

nav_msgs::OccupancyGrid ToRos(const planning::OccupancyGrid& g, const std::string& frame,
                              const ros::Time& stamp) {
  nav_msgs::OccupancyGrid m;
  m.header.stamp = stamp;
  m.header.frame_id = frame;
  m.info.map_load_time = stamp;
  m.info.resolution = static_cast<float>(g.resolution_m());
  m.info.width = static_cast<std::uint32_t>(g.width());
  m.info.height = static_cast<std::uint32_t>(g.height());
  m.info.origin.position.x = g.origin_x_m();
  m.info.origin.position.y = g.origin_y_m();
  m.info.origin.orientation = YawQuaternion(g.origin_yaw_rad());
  m.data.resize(static_cast<size_t>(g.width()) * static_cast<size_t>(g.height()));
  for (int r = 0; r < g.height(); ++r) {
    for (int c = 0; c < g.width(); ++c) {
      const planning::Cell v = g.at({c, r});
      m.data[static_cast<size_t>(r) * g.width() + c] = v == planning::Cell::kFree       ? 0
                                                       : v == planning::Cell::kOccupied ? 100
                                                                                        : -1;
    }
  }
  return m;
}

planning::OccupancyGrid FromRos(const nav_msgs::OccupancyGrid& m) {
  const auto& i = m.info;
  if (i.width == 0 || i.height == 0 ||
      static_cast<long long>(i.width) * i.height > planning::kMaxMapCells) {
    throw std::runtime_error(
        fmt::format("map: info.width x info.height = {} x {}: must be 1 to "
                    "{} cells",
                    i.width, i.height, planning::kMaxMapCells));
  }
  if (!(i.resolution > 1e-4f && i.resolution <= 100.0f))
    throw std::runtime_error(
        fmt::format("map: info.resolution {} m: must be in (1e-4, 100]", i.resolution));
  if (m.data.size() != static_cast<size_t>(i.width) * i.height) {
    throw std::runtime_error(
        fmt::format("map: {} data for {} x {} cells", m.data.size(), i.width, i.height));
  }
  Finite(i.origin.position.x, "map: info.origin.position.x");
  Finite(i.origin.position.y, "map: info.origin.position.y");
  const double yaw = YawOf(i.origin.orientation);
  Finite(yaw, "map: info.origin.orientation");
  // The message's float32 resolution back to the decimal it was made from (0.05f is
  // 0.0500000007: a grid that far off shifts every cell of a large map).
  const double resolution = std::strtod(fmt::format("{:.7g}", i.resolution).c_str(), nullptr);
  planning::OccupancyGrid g(static_cast<int>(i.width), static_cast<int>(i.height), resolution,
                            i.origin.position.x, i.origin.position.y, planning::Cell::kUnknown,
                            yaw);
  for (std::uint32_t r = 0; r < i.height; ++r) {
    for (std::uint32_t c = 0; c < i.width; ++c) {
      const int v = m.data[static_cast<size_t>(r) * i.width + c];
      const planning::Cell cell = v >= 65               ? planning::Cell::kOccupied
                                  : (v >= 0 && v <= 19) ? planning::Cell::kFree
                                                        : planning::Cell::kUnknown;
      g.set({static_cast<int>(c), static_cast<int>(r)}, cell);
    }
  }
  return g;
}

nav_msgs::Path ToPath(const std::vector<Vector2d>& points, const std::string& frame,
                      const ros::Time& stamp) {
  nav_msgs::Path p;
  p.header.stamp = stamp;
  p.header.frame_id = frame;
  for (size_t k = 0; k < points.size(); ++k) {
    geometry_msgs::PoseStamped ps;
    ps.header = p.header;
    ps.pose.position.x = points[k].x();
    ps.pose.position.y = points[k].y();
    const Vector2d d = k + 1 < points.size() ? Vector2d(points[k + 1] - points[k])
                       : k > 0               ? Vector2d(points[k] - points[k - 1])
                                             : Vector2d::UnitX();
    ps.pose.orientation = YawQuaternion(std::atan2(d.y(), d.x()));
    p.poses.push_back(ps);
  }
  return p;
}

std::vector<Vector2d> FromPath(const nav_msgs::Path& m) {
  std::vector<Vector2d> out;
  out.reserve(m.poses.size());
  for (const auto& ps : m.poses) {
    Finite(ps.pose.position.x, "path: pose.position.x");
    Finite(ps.pose.position.y, "path: pose.position.y");
    out.emplace_back(ps.pose.position.x, ps.pose.position.y);
  }
  return out;
}

nav_msgs::Path ToPath(const vehicle::ReferenceTrajectory& ref, const std::string& frame,
                      const ros::Time& stamp, const ros::Time& origin) {
  nav_msgs::Path p;
  p.header.stamp = stamp;
  p.header.frame_id = frame;
  p.poses.reserve(ref.samples().size());
  for (const vehicle::ReferenceState& s : ref.samples()) {
    geometry_msgs::PoseStamped ps;
    ps.header.frame_id = frame;
    ps.header.stamp = origin + ros::Duration(s.t_s);
    ps.pose.position.x = s.x_m;
    ps.pose.position.y = s.y_m;
    ps.pose.orientation = YawQuaternion(s.yaw_rad);
    p.poses.push_back(ps);
  }
  return p;
}

vehicle::ReferenceTrajectory ReferenceFromPath(const nav_msgs::Path& m, const ros::Time& origin) {
  std::vector<vehicle::ReferenceState> samples;
  samples.reserve(m.poses.size());
  double yaw_prev = 0.0;
  for (const auto& ps : m.poses) {
    vehicle::ReferenceState s;
    s.t_s = (ps.header.stamp - origin).toSec();
    s.x_m = ps.pose.position.x;
    s.y_m = ps.pose.position.y;
    const double yaw = YawOf(ps.pose.orientation);
    Finite(s.x_m, "reference: pose.position.x");
    Finite(s.y_m, "reference: pose.position.y");
    Finite(yaw, "reference: pose.orientation");
    // Unwrapped, as the reference's yaw is.
    s.yaw_rad = samples.empty() ? yaw : yaw_prev + std::remainder(yaw - yaw_prev, 2.0 * M_PI);
    yaw_prev = s.yaw_rad;
    if (!samples.empty()) {
      vehicle::ReferenceState& b = samples.back();
      const double dt = s.t_s - b.t_s;
      if (dt < 0.0) throw std::runtime_error("reference: pose times go backwards");
      const double ds = std::hypot(s.x_m - b.x_m, s.y_m - b.y_m);
      s.s_m = b.s_m + ds;
      if (dt > 0.0) {
        b.v_mps = ds / dt;
        b.omega_radps = (s.yaw_rad - b.yaw_rad) / dt;
      }
      s.v_mps = b.v_mps;
      s.omega_radps = b.omega_radps;
    }
    samples.push_back(s);
  }
  return vehicle::ReferenceTrajectory(std::move(samples), "ros");
}

namespace {
constexpr const char* kObstacleFields[] = {"x", "y", "z", "vx", "vy", "radius"};
constexpr std::uint32_t kObstacleStep = 6 * 4;
}  // namespace

sensor_msgs::PointCloud2 ToRos(const std::vector<navigation::Obstacle>& obstacles,
                               const std::string& frame, const ros::Time& stamp) {
  sensor_msgs::PointCloud2 c;
  c.header.stamp = stamp;
  c.header.frame_id = frame;
  c.height = 1;
  c.width = static_cast<std::uint32_t>(obstacles.size());
  c.is_bigendian = false;
  c.is_dense = true;
  c.point_step = kObstacleStep;
  c.row_step = c.width * kObstacleStep;
  for (std::uint32_t k = 0; k < 6; ++k) {
    sensor_msgs::PointField f;
    f.name = kObstacleFields[k];
    f.offset = 4 * k;
    f.datatype = sensor_msgs::PointField::FLOAT32;
    f.count = 1;
    c.fields.push_back(f);
  }
  c.data.resize(c.row_step);
  std::uint8_t* p = c.data.data();
  for (const navigation::Obstacle& o : obstacles) {
    const float v[6] = {static_cast<float>(o.position_m.x()),
                        static_cast<float>(o.position_m.y()),
                        0.0f,
                        static_cast<float>(o.velocity_mps.x()),
                        static_cast<float>(o.velocity_mps.y()),
                        static_cast<float>(o.radius_m)};
    std::memcpy(p, v, sizeof v);
    p += kObstacleStep;
  }
  return c;
}

std::vector<navigation::Obstacle> ObstaclesFromRos(const sensor_msgs::PointCloud2& m) {
  if (m.is_bigendian) throw std::runtime_error("obstacles: big-endian data are not supported");
  long offset[6];
  for (int k = 0; k < 6; ++k) {
    offset[k] = -1;
    for (const auto& f : m.fields) {
      if (f.name == kObstacleFields[k] && f.datatype == sensor_msgs::PointField::FLOAT32 &&
          f.offset + 4 <= m.point_step)
        offset[k] = f.offset;
    }
    if (offset[k] < 0 && k != 2)
      throw std::runtime_error(std::string("obstacles: no float32 field '") + kObstacleFields[k] +
                               "'");
  }
  const size_t n = static_cast<size_t>(m.width) * m.height;
  if (n > 100000 || m.row_step < static_cast<size_t>(m.width) * m.point_step ||
      m.data.size() < static_cast<size_t>(m.height) * m.row_step)
    throw std::runtime_error(fmt::format("obstacles: {} points in {} bytes", n, m.data.size()));
  std::vector<navigation::Obstacle> out(n);
  for (size_t k = 0; k < n; ++k) {
    const std::uint8_t* p =
        m.data.data() + (k / m.width) * m.row_step + (k % m.width) * m.point_step;
    auto read = [&](int field) {
      float v;
      std::memcpy(&v, p + offset[field], 4);
      if (!std::isfinite(v))
        throw std::runtime_error(
            fmt::format("obstacles: point {}: {} is not finite", k, kObstacleFields[field]));
      return static_cast<double>(v);
    };
    out[k].position_m = {read(0), read(1)};
    out[k].velocity_mps = {read(3), read(4)};
    out[k].radius_m = read(5);
    if (!(out[k].radius_m > 0.0 && out[k].radius_m <= 100.0))
      throw std::runtime_error(
          fmt::format("obstacles: point {}: radius {} m outside (0, 100]", k, out[k].radius_m));
    if (out[k].velocity_mps.norm() > 100.0)
      throw std::runtime_error(fmt::format("obstacles: point {}: speed above 100 m/s", k));
  }
  return out;
}

diagnostic_msgs::DiagnosticArray ToRos(const TickRecord& r) {
  diagnostic_msgs::DiagnosticArray a;
  a.header.stamp = r.stamp;
  const navigation::TickOutput& o = r.out;
  diagnostic_msgs::DiagnosticStatus s;
  s.level = o.protective_stop ? diagnostic_msgs::DiagnosticStatus::WARN
                              : diagnostic_msgs::DiagnosticStatus::OK;
  s.name = "strnav_node: tick";
  s.message = navigation::ToString(o.mode);
  s.values = {Kv("mode", navigation::ToString(o.mode)),
              Kv("leg", Num(o.leg)),
              Kv("v_mps", Num(o.v_mps)),
              Kv("steer_rad", Num(o.steer_rad)),
              Kv("source", o.source),
              Kv("solve_time_s", Num(o.solve_time_s)),
              Kv("x_m", Num(o.pose.x_m)),
              Kv("y_m", Num(o.pose.y_m)),
              Kv("yaw_rad", Num(o.pose.yaw_rad)),
              Kv("protective_stop", o.protective_stop ? "1" : "0"),
              Kv("reference_revision", Num(static_cast<double>(r.reference_revision))),
              Kv("events", Num(static_cast<double>(o.events.size())))};
  a.status.push_back(s);
  for (const navigation::Event& e : o.events) {
    diagnostic_msgs::DiagnosticStatus es;
    es.level = diagnostic_msgs::DiagnosticStatus::OK;
    es.name = std::string("strnav_node: ") + navigation::ToString(e.kind);
    es.message = e.text;
    es.values = {Kv("kind", navigation::ToString(e.kind)),
                 Kv("t_s", Num(e.t_s)),
                 Kv("leg", Num(e.leg)),
                 Kv("from", navigation::ToString(e.from)),
                 Kv("to", navigation::ToString(e.to)),
                 Kv("distance_m", Num(e.distance_m))};
    a.status.push_back(es);
  }
  return a;
}

TickRecord FromRos(const diagnostic_msgs::DiagnosticArray& m) {
  if (m.status.empty()) throw std::runtime_error("tick record: no status");
  TickRecord r;
  r.stamp = m.header.stamp;
  const Values v(m.status[0]);
  navigation::TickOutput& o = r.out;
  const auto mode = ModeOf(v.Text("mode"));
  if (!mode) throw std::runtime_error("tick record: mode: '" + v.Text("mode") + "' is not a mode");
  o.mode = *mode;
  o.leg = static_cast<int>(v.Integer("leg"));
  o.v_mps = v.Number("v_mps");
  o.steer_rad = v.Number("steer_rad");
  o.source = v.Text("source");
  o.solve_time_s = v.Number("solve_time_s");
  o.pose = {v.Number("x_m"), v.Number("y_m"), v.Number("yaw_rad")};
  o.protective_stop = v.Text("protective_stop") == "1";
  r.reference_revision = v.Integer("reference_revision");
  const long events = v.Integer("events");
  if (events != static_cast<long>(m.status.size()) - 1)
    throw std::runtime_error(
        fmt::format("tick record: events: {} announced, {} given", events, m.status.size() - 1));
  for (size_t k = 1; k < m.status.size(); ++k) {
    const Values ev(m.status[k]);
    navigation::Event e;
    const auto kind = EventKindOf(ev.Text("kind"));
    const auto from = ModeOf(ev.Text("from")), to = ModeOf(ev.Text("to"));
    if (!kind || !from || !to)
      throw std::runtime_error("tick record: event " + std::to_string(k) + ": unknown names");
    e.kind = *kind;
    e.from = *from;
    e.to = *to;
    e.t_s = ev.Number("t_s");
    e.leg = static_cast<int>(ev.Integer("leg"));
    e.distance_m = ev.Number("distance_m");
    e.text = m.status[k].message;
    o.events.push_back(std::move(e));
  }
  return r;
}

std::optional<navigation::EventKind> EventKindOf(const std::string& name) {
  for (int k = 0; k <= static_cast<int>(navigation::EventKind::kFinished); ++k) {
    const auto e = static_cast<navigation::EventKind>(k);
    if (name == navigation::ToString(e)) return e;
  }
  return std::nullopt;
}

std::optional<navigation::Mode> ModeOf(const std::string& name) {
  for (int k = 0; k <= static_cast<int>(navigation::Mode::kFinished); ++k) {
    const auto m = static_cast<navigation::Mode>(k);
    if (name == navigation::ToString(m)) return m;
  }
  return std::nullopt;
}

}  // namespace strnav::ros_node
