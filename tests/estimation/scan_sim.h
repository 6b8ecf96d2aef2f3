// Constructed scenes for the scan-matching tests: walls as segments, and CARMEN scans
// ray-cast against them with known poses.
#pragma once

#include <cmath>
#include <limits>
#include <vector>

#include <Eigen/Core>

#include "strnav/estimation/carmen.h"
#include "strnav/optimization/se2.h"

namespace strnav::estimation::testing {

using opt::SE2;

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;

struct Segment {
  Eigen::Vector2d a, b;
};

// A 361-beam, 180-degree scan ray-cast from the laser pose T_world_laser against the
// segments; beams without a hit (or beyond 80 m) get the no-return range 81.91 m.
inline CarmenLaserScan RayCast(const std::vector<Segment>& walls, const SE2& T_world_laser) {
  CarmenLaserScan scan;
  scan.angle_min_rad = -kPi / 2;
  scan.angle_increment_rad = kPi / 360;
  for (int k = 0; k < 361; ++k) {
    const double a = scan.angle_min_rad + k * scan.angle_increment_rad;
    const Eigen::Vector2d o = T_world_laser.translation();
    const Eigen::Vector2d d(std::cos(T_world_laser.angle() + a),
                            std::sin(T_world_laser.angle() + a));
    double best = std::numeric_limits<double>::infinity();
    for (const Segment& s : walls) {
      const Eigen::Vector2d e = s.b - s.a;
      const double den = d.x() * (-e.y()) - d.y() * (-e.x());
      if (std::abs(den) < 1e-12) continue;
      const Eigen::Vector2d w = s.a - o;
      const double t = (w.x() * (-e.y()) - w.y() * (-e.x())) / den;
      const double u = (d.x() * w.y() - d.y() * w.x()) / den;
      if (t > 0 && u >= 0 && u <= 1) best = std::min(best, t);
    }
    scan.ranges_m.push_back(best < 80.0 ? best : 81.91);
  }
  return scan;
}

inline std::vector<Segment> Room() {
  // An 8 m x 6 m room with a 1 m x 1 m pillar off-centre.
  return {{{-4, -3}, {4, -3}}, {{4, -3}, {4, 3}}, {{4, 3}, {-4, 3}}, {{-4, 3}, {-4, -3}},
          {{1, 1}, {2, 1}},    {{2, 1}, {2, 2}},  {{2, 2}, {1, 2}},  {{1, 2}, {1, 1}}};
}

}  // namespace strnav::estimation::testing
