#include "strnav/vehicle/reference.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "strnav/common/atomic_file.h"
#include "strnav/common/params.h"
#include "strnav/common/text_lines.h"

namespace strnav::vehicle {
namespace {

double Unwrap(double previous, double angle) {
  return previous + std::remainder(angle - previous, 2.0 * M_PI);
}

void CheckGenerator(double speed, double dt, double size, const char* what) {
  if (!(speed > 0.0) || !std::isfinite(speed)) {
    throw std::invalid_argument(std::string(what) + ": speed must be > 0");
  }
  if (!(dt > 0.0) || !std::isfinite(dt)) {
    throw std::invalid_argument(std::string(what) + ": dt must be > 0");
  }
  if (!(size > 0.0) || !std::isfinite(size)) {
    throw std::invalid_argument(std::string(what) + ": size must be > 0");
  }
}

// Constant-speed samples of a path given as a position and heading function of arc
// length s in [0, length]; omega from the yaw difference over each interval.
template <typename PathFn>
ReferenceTrajectory SampleAtConstantSpeed(const PathFn& path, double length, double speed,
                                          double dt, const std::string& name) {
  const int n = static_cast<int>(std::ceil(length / (speed * dt) - 1e-9));
  std::vector<ReferenceState> out(n + 1);
  for (int k = 0; k <= n; ++k) {
    const double s = std::min(length, k * speed * dt);
    ReferenceState& r = out[k];
    r.t_s = k == n ? length / speed : k * dt;
    path(s, &r.x_m, &r.y_m, &r.yaw_rad);
    if (k > 0) r.yaw_rad = Unwrap(out[k - 1].yaw_rad, r.yaw_rad);
    r.v_mps = speed;
  }
  for (int k = 0; k < n; ++k) {
    out[k].omega_radps = (out[k + 1].yaw_rad - out[k].yaw_rad) / (out[k + 1].t_s - out[k].t_s);
  }
  out[n].omega_radps = n > 0 ? out[n - 1].omega_radps : 0.0;
  return ReferenceTrajectory(std::move(out), name);
}

}  // namespace

ReferenceTrajectory::ReferenceTrajectory(std::vector<ReferenceState> samples, std::string name)
    : samples_(std::move(samples)), name_(std::move(name)) {
  if (samples_.empty()) throw std::invalid_argument("reference: no samples");
  for (size_t i = 0; i < samples_.size(); ++i) {
    ReferenceState& r = samples_[i];
    const std::string at = "reference sample " + std::to_string(i);
    if (!std::isfinite(r.t_s) || !std::isfinite(r.x_m) || !std::isfinite(r.y_m) ||
        !std::isfinite(r.yaw_rad) || !std::isfinite(r.v_mps) || !std::isfinite(r.omega_radps)) {
      throw std::invalid_argument(at + ": non-finite value");
    }
    if (i == 0) {
      r.s_m = 0.0;
      continue;
    }
    const ReferenceState& p = samples_[i - 1];
    if (!(r.t_s > p.t_s)) {
      throw std::invalid_argument(at + ": time " + params::Shortest(r.t_s) +
                                  " does not increase (previous " + params::Shortest(p.t_s) + ")");
    }
    r.yaw_rad = Unwrap(p.yaw_rad, r.yaw_rad);
    r.s_m = p.s_m + std::hypot(r.x_m - p.x_m, r.y_m - p.y_m);
  }
}

ReferenceState ReferenceTrajectory::At(double t) const {
  if (!(t > samples_.front().t_s)) return samples_.front();
  if (t >= samples_.back().t_s) {
    ReferenceState r = samples_.back();
    r.t_s = t;
    r.v_mps = r.omega_radps = 0.0;
    return r;
  }
  const auto it = std::upper_bound(samples_.begin(), samples_.end(), t,
                                   [](double tt, const ReferenceState& s) { return tt < s.t_s; });
  const ReferenceState& b = *it;
  const ReferenceState& a = *(it - 1);
  const double w = (t - a.t_s) / (b.t_s - a.t_s);
  ReferenceState r;
  r.t_s = t;
  r.x_m = a.x_m + w * (b.x_m - a.x_m);
  r.y_m = a.y_m + w * (b.y_m - a.y_m);
  r.yaw_rad = a.yaw_rad + w * (b.yaw_rad - a.yaw_rad);
  r.v_mps = a.v_mps + w * (b.v_mps - a.v_mps);
  r.omega_radps = a.omega_radps;  // u_ref is held over each interval
  r.s_m = a.s_m + w * (b.s_m - a.s_m);
  return r;
}

PathProjection ReferenceTrajectory::Project(double x, double y, int hint, int back,
                                            int ahead) const {
  const int last = static_cast<int>(samples_.size()) - 1;
  PathProjection best;
  best.distance_m = std::numeric_limits<double>::infinity();
  if (last == 0) {
    const ReferenceState& r = samples_[0];
    return {std::hypot(x - r.x_m, y - r.y_m), 0.0, r.t_s, r.yaw_rad, 0};
  }
  int lo = 0, hi = last - 1;
  if (hint >= 0) {
    lo = std::max(0, hint - back);
    hi = std::min(last - 1, hint + ahead);
  }
  for (int i = lo; i <= hi; ++i) {
    const ReferenceState& a = samples_[i];
    const ReferenceState& b = samples_[i + 1];
    const double dx = b.x_m - a.x_m, dy = b.y_m - a.y_m, len2 = dx * dx + dy * dy;
    const double w =
        len2 > 0.0 ? std::clamp(((x - a.x_m) * dx + (y - a.y_m) * dy) / len2, 0.0, 1.0) : 0.0;
    const double px = a.x_m + w * dx, py = a.y_m + w * dy;
    const double d = std::hypot(x - px, y - py);
    if (d < best.distance_m) {
      best.distance_m = d;
      best.s_m = a.s_m + w * (b.s_m - a.s_m);
      best.t_s = a.t_s + w * (b.t_s - a.t_s);
      best.yaw_rad = a.yaw_rad + w * (b.yaw_rad - a.yaw_rad);
      best.segment = i;
    }
  }
  return best;
}

ReferenceTrajectory MakeLemniscate(double speed, double dt, double a) {
  CheckGenerator(speed, dt, a, "lemniscate");
  // Arc length of s -> (A sin s, A sin s cos s) on a fine grid, inverted by
  // interpolation (the speed is constant along the path).
  const int m = 20000;
  std::vector<double> arc(m + 1, 0.0);
  auto pos = [a](double s, double* x, double* y) {
    *x = a * std::sin(s);
    *y = a * std::sin(s) * std::cos(s);
  };
  for (int i = 1; i <= m; ++i) {
    double x0, y0, x1, y1;
    pos(2.0 * M_PI * (i - 1) / m, &x0, &y0);
    pos(2.0 * M_PI * i / m, &x1, &y1);
    arc[i] = arc[i - 1] + std::hypot(x1 - x0, y1 - y0);
  }
  const double length = arc[m];
  auto path = [&](double s_arc, double* x, double* y, double* yaw) {
    const auto it = std::lower_bound(arc.begin(), arc.end(), s_arc);
    const int i = std::clamp(static_cast<int>(it - arc.begin()), 1, m);
    const double w = (s_arc - arc[i - 1]) / (arc[i] - arc[i - 1]);
    const double s = 2.0 * M_PI * (i - 1 + w) / m;
    pos(s, x, y);
    *yaw = std::atan2(a * std::cos(2.0 * s), a * std::cos(s));  // (dx/ds, dy/ds)
  };
  return SampleAtConstantSpeed(path, length, speed, dt, "lemniscate");
}

ReferenceTrajectory MakeSquare(double speed, double dt, double side) {
  CheckGenerator(speed, dt, side, "square");
  auto path = [side](double s, double* x, double* y, double* yaw) {
    const int edge = std::min(3, static_cast<int>(std::floor(s / side)));
    const double d = s - edge * side;
    static const double kCorner[4][2] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
    static const double kDir[4][2] = {{1, 0}, {0, 1}, {-1, 0}, {0, -1}};
    *x = side * kCorner[edge][0] + d * kDir[edge][0];
    *y = side * kCorner[edge][1] + d * kDir[edge][1];
    *yaw = edge * 0.5 * M_PI;
  };
  return SampleAtConstantSpeed(path, 4.0 * side, speed, dt, "square");
}

ReferenceTrajectory MakeCircle(double speed, double dt, double radius) {
  CheckGenerator(speed, dt, radius, "circle");
  auto path = [radius](double s, double* x, double* y, double* yaw) {
    const double th = s / radius;
    *x = radius * std::sin(th);
    *y = radius * (1.0 - std::cos(th));
    *yaw = th;
  };
  return SampleAtConstantSpeed(path, 2.0 * M_PI * radius, speed, dt, "circle");
}

namespace {

// The columns of a reference CSV and the largest magnitude each may have.
struct Column {
  const char* name;
  const char* unit;
  double limit;
};
constexpr Column kColumns[6] = {{"t", "s", 1e6},     {"x", "m", 1e6},
                                {"y", "m", 1e6},     {"yaw", "rad", 1e6},
                                {"v", "m/s", 100.0}, {"omega", "rad/s", 100.0}};
constexpr double kMaxReferenceSpan_s = 86400.0;

}  // namespace

ReferenceTrajectory LoadReferenceCsv(const std::string& path) {
  text::RequireRegularFile(path);
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open");
  std::string line;
  int line_no = 0;
  auto fail = [&](const std::string& what) {
    throw std::runtime_error(path + ":" + std::to_string(line_no) + ": " + what);
  };
  std::vector<ReferenceState> samples;
  while (std::getline(in, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    line.erase(std::remove(line.begin(), line.end(), ' '), line.end());
    if (line.empty()) continue;
    if (line_no == 1) {
      if (line != "t,x,y,yaw,v,omega") fail("expected the header 't,x,y,yaw,v,omega'");
      continue;
    }
    std::stringstream ss(line);
    double v[6];
    for (int i = 0; i < 6; ++i) {
      std::string cell;
      if (!std::getline(ss, cell, ',')) fail("expected 6 comma-separated values");
      char* end = nullptr;
      v[i] = std::strtod(cell.c_str(), &end);
      if (cell.empty() || *end != '\0') fail("bad number '" + cell + "'");
      if (!std::isfinite(v[i])) fail("non-finite value '" + cell + "'");
      const std::string why = params::Between(-kColumns[i].limit, kColumns[i].limit).Check(v[i]);
      if (!why.empty()) fail(std::string(kColumns[i].name) + ": " + why + " " + kColumns[i].unit);
    }
    std::string extra;
    if (std::getline(ss, extra, ',')) fail("more than 6 values");
    if (!samples.empty() && !(v[0] > samples.back().t_s)) fail("time does not increase");
    ReferenceState r;
    r.t_s = v[0];
    r.x_m = v[1];
    r.y_m = v[2];
    r.yaw_rad = v[3];
    r.v_mps = v[4];
    r.omega_radps = v[5];
    samples.push_back(r);
  }
  if (line_no == 0) fail("empty file");
  if (samples.size() < 2) fail("needs at least 2 samples");
  // The trajectory is sampled at the control rate: a span of 1e7 s asked for 3e8 samples.
  const double span = samples.back().t_s - samples.front().t_s;
  if (span > kMaxReferenceSpan_s) {
    fail("the samples span " + params::Shortest(span) + " s, more than " +
         params::Shortest(kMaxReferenceSpan_s) + " s (a day)");
  }
  std::string name = path.substr(path.find_last_of('/') + 1);
  return ReferenceTrajectory(std::move(samples), name.substr(0, name.rfind('.')));
}

ReferenceTrajectory MakeReference(const std::string& name, double speed, double dt) {
  if (name == "lemniscate") return MakeLemniscate(speed, dt);
  if (name == "square") return MakeSquare(speed, dt);
  if (name == "circle") return MakeCircle(speed, dt);
  return LoadReferenceCsv(name);
}

void WriteReferenceCsv(const std::string& path, const ReferenceTrajectory& reference) {
  std::string csv = "t,x,y,yaw,v,omega\n";
  char line[256];
  for (const ReferenceState& r : reference.samples()) {
    std::snprintf(line, sizeof(line), "%.4f,%.5f,%.5f,%.6f,%.5f,%.6f\n", r.t_s, r.x_m, r.y_m,
                  r.yaw_rad, r.v_mps, r.omega_radps);
    csv += line;
  }
  WriteFileAtomic(path, csv);
}

}  // namespace strnav::vehicle
