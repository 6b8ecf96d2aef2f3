#include "strnav/vehicle/scenario.h"

#include <algorithm>
#include <filesystem>
#include <stdexcept>

#include <fmt/format.h>

#include "strnav/common/params_yaml.h"
#include "strnav/common/yaml_reader.h"
#include "strnav/vehicle/vehicle_config.h"

namespace strnav::vehicle {
namespace {

namespace fs = std::filesystem;
using yaml::MapReader;
constexpr double kDeg = M_PI / 180.0;
constexpr double kBig = 1e6;  // bound on coordinates and sizes (metres)

void Required(const MapReader& r, const char* key) {
  if (!r.Has(key)) r.FailAt(key, "is required");
}

/// The list under `key` (empty when missing); each element read by `item`.
template <typename F>
void ForEach(MapReader& r, const char* key, F&& item) {
  const YAML::Node list = r.Node(key);
  if (!list.IsDefined() || list.IsNull()) return;
  if (!list.IsSequence()) r.FailAt(key, "needs a list");
  for (size_t k = 0; k < list.size(); ++k) {
    MapReader e(r.file(), list[k], r.Name(key) + "[" + std::to_string(k) + "].");
    item(e);
    e.Finish();
  }
}

std::vector<Eigen::Vector2d> Points(MapReader& r, const char* key, size_t min_points) {
  const YAML::Node list = r.Node(key);
  if (!list.IsDefined() || list.IsNull()) r.FailAt(key, "is required");
  if (!list.IsSequence() || list.size() < min_points) {
    r.FailAt(key, "needs a list of at least " + std::to_string(min_points) + " [x, y] points");
  }
  std::vector<Eigen::Vector2d> out;
  for (const YAML::Node& p : list) {
    bool ok = p.IsSequence() && p.size() == 2;
    Eigen::Vector2d v;
    for (int i = 0; ok && i < 2; ++i) {
      try {
        v[i] = p[i].as<double>();
      } catch (const YAML::Exception&) {
        ok = false;
      }
    }
    if (!ok || !v.allFinite()) {
      yaml::Fail(r.file(), p.Mark(), r.Name(key) + ": needs finite [x, y] points");
    }
    for (int i = 0; i < 2; ++i) {
      if (const std::string why = params::Between(-kBig, kBig).Check(v[i]); !why.empty())
        yaml::Fail(r.file(), p.Mark(), r.Name(key) + ": " + why + " m");
    }
    out.push_back(v);
  }
  return out;
}

// Fails unless every value of `key` lies within [-limit, limit] (in `unit`).
void CheckEntries(MapReader& r, const char* key, const std::vector<double>& v, double limit,
                  const char* unit) {
  for (size_t i = 0; i < v.size(); ++i) {
    if (const std::string why = params::Between(-limit, limit).Check(v[i]); !why.empty())
      r.FailAt(key, "entry " + std::to_string(i) + ": " + why + " " + unit);
  }
}
Eigen::Vector3d Vec3(MapReader& r, const char* key, const Eigen::Vector3d& def) {
  const std::vector<double> v = r.Numbers(key, {def.x(), def.y(), def.z()}, 3);
  CheckEntries(r, key, v, kBig, "m");
  return {v[0], v[1], v[2]};
}
Eigen::Vector2d Vec2(MapReader& r, const char* key, double limit, const char* unit) {
  const std::vector<double> v = r.Numbers(key, {0.0, 0.0}, 2);
  CheckEntries(r, key, v, limit, unit);
  return {v[0], v[1]};
}

Mount ReadMount(MapReader& parent) {
  MapReader r(parent.file(), parent.Node("mount"), parent.Name("mount."));
  Mount m;
  m.x_m = r.Number("x_m", 0.0, -100, 100);
  m.y_m = r.Number("y_m", 0.0, -100, 100);
  m.z_m = r.Number("z_m", 0.0, -100, 100);
  m.roll_rad = r.Number("roll_deg", 0.0, -180, 180) * kDeg;
  m.pitch_rad = r.Number("pitch_deg", 0.0, -90, 90) * kDeg;
  m.yaw_rad = r.Number("yaw_deg", 0.0, -360, 360) * kDeg;
  r.Finish();
  return m;
}

double Rate(MapReader& r, double def, double sim_rate_hz) {
  const double v = r.Positive("rate_hz", def);
  if (v > sim_rate_hz + 1e-9) {
    r.FailAt("rate_hz", fmt::format("{:g} exceeds the simulation rate_hz {:g}", v, sim_rate_hz));
  }
  return v;
}

LidarParams ReadLidar(MapReader& r, LidarParams p, double sim_rate_hz) {
  p.enabled = true;
  p.rate_hz = Rate(r, p.rate_hz, sim_rate_hz);
  p.mount = ReadMount(r);
  p.rings = r.Integer("rings", p.rings, 1, 256);
  p.min_elevation_rad = r.Number("min_elevation_deg", p.min_elevation_rad / kDeg, -90, 90) * kDeg;
  p.max_elevation_rad = r.Number("max_elevation_deg", p.max_elevation_rad / kDeg, -90, 90) * kDeg;
  if (p.max_elevation_rad < p.min_elevation_rad) {
    r.FailAt("max_elevation_deg", "must be >= min_elevation_deg");
  }
  p.fov_rad = r.Positive("fov_deg", p.fov_rad / kDeg, 360) * kDeg;
  // At most 36000 beams a turn (a LiDAR at 1e-6 deg cast 3.6e8 rays a scan and ran on
  // without end).
  p.resolution_rad = r.Number("resolution_deg", p.resolution_rad / kDeg, 0.01, 180) * kDeg;
  p.min_range_m = r.Number("min_range_m", p.min_range_m, 0, 1000);
  p.max_range_m = r.Positive("max_range_m", p.max_range_m, 1000);
  if (p.max_range_m <= p.min_range_m) r.FailAt("max_range_m", "must be > min_range_m");
  p.range_sigma_m = r.Number("range_sigma_m", p.range_sigma_m, 0, 10);
  return p;
}

void ReadSensors(MapReader& parent, double sim_rate_hz, SensorSuite* s) {
  MapReader r(parent.file(), parent.Node("sensors"), "sensors.");
  auto section = [&](const char* key, auto&& read) {
    if (!r.Has(key)) {
      r.Node(key);  // mark as known
      return;
    }
    MapReader q(r.file(), r.Node(key), r.Name(key) + ".");
    read(q);
    q.Finish();
  };
  section("ground_truth", [&](MapReader& q) {
    s->ground_truth_rate_hz = Rate(q, s->ground_truth_rate_hz, sim_rate_hz);
  });
  section("encoders", [&](MapReader& q) {
    EncoderParams& e = s->encoders;
    e.enabled = true;
    e.rate_hz = Rate(q, e.rate_hz, sim_rate_hz);
    e.speed_sigma_mps = q.Number("speed_sigma_mps", e.speed_sigma_mps, 0, 10);
    e.steer_sigma_rad = q.Number("steer_sigma_rad", e.steer_sigma_rad, 0, 1);
  });
  section("imu", [&](MapReader& q) {
    ImuParams& i = s->imu;
    i.enabled = true;
    i.rate_hz = Rate(q, i.rate_hz, sim_rate_hz);
    i.mount = ReadMount(q);
    i.gyro_noise_density = q.Number("gyro_noise_density", i.gyro_noise_density, 0, 1);
    i.gyro_random_walk = q.Number("gyro_random_walk", i.gyro_random_walk, 0, 1);
    i.accel_noise_density = q.Number("accel_noise_density", i.accel_noise_density, 0, 10);
    i.accel_random_walk = q.Number("accel_random_walk", i.accel_random_walk, 0, 10);
  });
  section("lidar_2d", [&](MapReader& q) {
    LidarParams d;
    d.fov_rad = 270 * kDeg;
    d.resolution_rad = 0.5 * kDeg;
    s->lidar_2d = ReadLidar(q, d, sim_rate_hz);
  });
  section("lidar_3d", [&](MapReader& q) {
    LidarParams d;
    d.rings = 16;
    d.min_elevation_rad = -15 * kDeg;
    d.max_elevation_rad = 15 * kDeg;
    d.resolution_rad = 0.4 * kDeg;
    d.max_range_m = 50.0;
    d.range_sigma_m = 0.02;
    s->lidar_3d = ReadLidar(q, d, sim_rate_hz);
  });
  section("gps", [&](MapReader& q) {
    GpsParams& g = s->gps;
    g.enabled = true;
    g.rate_hz = Rate(q, g.rate_hz, sim_rate_hz);
    g.mount = ReadMount(q);
    g.position_sigma_m = q.Number("position_sigma_m", g.position_sigma_m, 0, 100);
    g.altitude_sigma_m = q.Number("altitude_sigma_m", g.altitude_sigma_m, 0, 100);
    g.origin_latitude_deg = q.Number("origin_latitude_deg", g.origin_latitude_deg, -89, 89);
    g.origin_longitude_deg = q.Number("origin_longitude_deg", g.origin_longitude_deg, -180, 180);
    g.origin_altitude_m = q.Number("origin_altitude_m", g.origin_altitude_m, -1000, 10000);
  });
  r.Finish();
}

void ReadWorld(MapReader& parent, Scene* scene) {
  MapReader r(parent.file(), parent.Node("world"), "world.");
  Scene::Options o;
  o.ground = r.Bool("ground", o.ground);
  o.ground_reflectivity = r.Number("ground_reflectivity", o.ground_reflectivity, 0, 1);
  o.grid_cell_m = r.Positive("grid_cell_m", o.grid_cell_m, 1000);
  *scene = Scene(o);
  ForEach(r, "boxes", [&](MapReader& e) {
    Box b;
    Required(e, "center_m");
    Required(e, "size_m");
    b.center_m = Vec3(e, "center_m", b.center_m);
    b.size_m = Vec3(e, "size_m", b.size_m);
    if (!(b.size_m.array() > 0).all()) e.FailAt("size_m", "must be > 0");
    b.yaw_rad = e.Number("yaw_rad", 0.0, -10, 10);
    b.reflectivity = e.Number("reflectivity", b.reflectivity, 0, 1);
    scene->AddBox(b);
  });
  ForEach(r, "cylinders", [&](MapReader& e) {
    Cylinder c;
    Required(e, "x_m");
    Required(e, "y_m");
    c.x_m = e.Number("x_m", 0, -kBig, kBig);
    c.y_m = e.Number("y_m", 0, -kBig, kBig);
    c.radius_m = e.Positive("radius_m", c.radius_m, kBig);
    c.height_m = e.Positive("height_m", c.height_m, kBig);
    c.z_min_m = e.Number("z_min_m", 0.0, -kBig, kBig);
    c.reflectivity = e.Number("reflectivity", c.reflectivity, 0, 1);
    scene->AddCylinder(c);
  });
  ForEach(r, "polygons", [&](MapReader& e) {
    ExtrudedPolygon p;
    p.points_m = Points(e, "points_m", 3);
    p.height_m = e.Positive("height_m", p.height_m, kBig);
    p.z_min_m = e.Number("z_min_m", 0.0, -kBig, kBig);
    p.reflectivity = e.Number("reflectivity", p.reflectivity, 0, 1);
    scene->AddPolygon(p);
  });
  r.Finish();
}

void ReadAgents(MapReader& r, Scene* scene) {
  ForEach(r, "agents", [&](MapReader& e) {
    MovingObstacle a;
    const bool box = e.String("shape", "cylinder", {"cylinder", "box"}) == "box";
    a.shape = box ? MovingObstacle::Shape::kBox : MovingObstacle::Shape::kCylinder;
    const double refl = e.Number("reflectivity", 0.5, 0, 1);
    if (box) {
      Required(e, "size_m");
      a.box.size_m = Vec3(e, "size_m", a.box.size_m);
      if (!(a.box.size_m.array() > 0).all()) e.FailAt("size_m", "must be > 0");
      a.box.center_m.z() = 0.5 * a.box.size_m.z();
      a.box.yaw_rad = e.Number("yaw_rad", 0.0, -10, 10);
      a.box.reflectivity = refl;
    } else {
      a.cylinder.radius_m = e.Positive("radius_m", 0.3, kBig);
      a.cylinder.height_m = e.Positive("height_m", 1.7, kBig);
      a.cylinder.reflectivity = refl;
    }
    AgentMotion& m = a.motion;
    if (e.Has("waypoints_m")) {
      m.kind = AgentMotion::Kind::kWaypoints;
      m.waypoints_m = Points(e, "waypoints_m", 2);
      m.speed_mps = e.Positive("speed_mps", 1.0, 100);
      m.loop = e.Bool("loop", true);
      if (e.Has("velocity_mps")) e.FailAt("velocity_mps", "cannot go with waypoints_m");
    } else {
      Required(e, "start_m");
      m.start_m = Vec2(e, "start_m", kBig, "m");
      m.velocity_mps = Vec2(e, "velocity_mps", 100, "m/s");
    }
    e.Node("waypoints_m");
    e.Node("speed_mps");
    e.Node("loop");
    e.Node("start_m");
    e.Node("velocity_mps");
    scene->AddAgent(a);
  });
}

Profile ReadScenarioProfile(MapReader& r) {
  const YAML::Node n = r.Node("profile");
  if (!n.IsDefined() || n.IsNull()) return IdealProfile();
  if (n.IsScalar()) {
    const std::string name = r.String("profile", "ideal", {"ideal", "realistic"});
    return name == "realistic" ? RealisticProfile() : IdealProfile();
  }
  return params::ReadNode(ProfileSchema(), n, r.file(), "profile.");
}

}  // namespace

DriveSegment Scenario::CommandAt(double t_s) const {
  const auto it = std::upper_bound(drive.begin(), drive.end(), t_s,
                                   [](double t, const DriveSegment& s) { return t < s.t_s; });
  if (it == drive.begin()) return {t_s, 0.0, 0.0};
  return *(it - 1);
}

namespace {
Scenario ReadScenario(const std::string& path);
}  // namespace

Scenario LoadScenario(const std::string& path) {
  try {
    return ReadScenario(path);
  } catch (const YAML::Exception& e) {  // a value of the wrong kind (a map for a number, ...)
    yaml::Fail(path, e.mark, e.msg);
  }
}

namespace {
Scenario ReadScenario(const std::string& path) {
  MapReader r(path, yaml::LoadFile(path));
  const fs::path dir = fs::path(path).parent_path();
  auto resolve = [&](const std::string& p) {
    return fs::path(p).is_absolute() ? p : (dir / p).lexically_normal().string();
  };
  Scenario s;
  s.path = path;
  s.name = r.String("name", fs::path(path).stem().string());
  Required(r, "duration_s");
  s.duration_s = r.Positive("duration_s", 0.0, 1e6);
  const double seed = r.Number("seed", 1.0, 0.0, 9007199254740992.0);
  if (seed != std::floor(seed)) r.FailAt("seed", "must be an integer");
  s.seed = static_cast<std::uint64_t>(seed);
  s.sim.rate_hz = r.Positive("rate_hz", s.sim.rate_hz, 100000);
  s.sim.profile = ReadScenarioProfile(r);
  if (r.Has("vehicle")) {
    const std::string v = resolve(r.String("vehicle", ""));
    if (!fs::is_regular_file(v)) r.FailAt("vehicle", "'" + v + "': no such file");
    s.sim.nominal = LoadVehicleConfig(v).ackermann;
  } else {
    r.Node("vehicle");
  }
  {
    Required(r, "start");
    MapReader q(path, r.Node("start"), "start.");
    Required(q, "x_m");
    Required(q, "y_m");
    s.start.x_m = q.Number("x_m", 0, -kBig, kBig);
    s.start.y_m = q.Number("y_m", 0, -kBig, kBig);
    s.start.yaw_rad = q.Number("yaw_rad", 0, -100, 100);
    q.Finish();
  }
  if (r.Has("map")) {
    MapReader q(path, r.Node("map"), "map.");
    Required(q, "path");
    MapReference m;
    m.path = resolve(q.String("path", ""));
    if (!fs::exists(m.path)) q.FailAt("path", "'" + m.path + "': no such file");
    m.height_m = q.Positive("height_m", m.height_m, kBig);
    m.unknown_occupied = q.Bool("unknown_occupied", m.unknown_occupied);
    q.Finish();
    s.map = m;
  } else {
    r.Node("map");
  }
  ReadWorld(r, &s.scene);
  ReadAgents(r, &s.scene);
  ReadSensors(r, s.sim.rate_hz, &s.sim.sensors);
  double last = -1.0;
  ForEach(r, "drive", [&](MapReader& e) {
    Required(e, "t_s");
    DriveSegment d;
    d.t_s = e.Number("t_s", 0, 0, 1e6);
    if (d.t_s <= last) e.FailAt("t_s", "must be greater than the previous segment's");
    last = d.t_s;
    d.v_mps = e.Number("v_mps", 0, -100, 100);
    d.steer_rad = e.Number("steer_rad", 0, -1.5, 1.5);
    s.drive.push_back(d);
  });
  r.Finish();
  return s;
}
}  // namespace

}  // namespace strnav::vehicle
