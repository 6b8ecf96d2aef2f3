// An outside project embedding the installed navigator: a 20 x 6 m room, one goal, the
// robot following the navigator's command through the kinematic bicycle.
#include <cmath>
#include <cstdio>

#include <strnav/navigation/navigator.h>
#include <strnav/vehicle/models.h>

int main() {
  strnav::planning::OccupancyGrid grid(400, 120, 0.05, 0.0, 0.0);
  for (int c = 0; c < grid.width(); ++c) {
    for (int r = 0; r < grid.height(); ++r) {
      const bool wall = c == 0 || r == 0 || c == grid.width() - 1 || r == grid.height() - 1;
      grid.set({c, r}, wall ? strnav::planning::Cell::kOccupied : strnav::planning::Cell::kFree);
    }
  }
  strnav::navigation::NavigatorConfig config;
  config.vehicle.ackermann.wheelbase_m = 0.65;
  config.controller.vehicle = config.vehicle.ackermann;
  config.pose_source = strnav::navigation::PoseSource::kExternal;
  const strnav::navigation::NavigationMap map(grid, config.vehicle.half_width_m + config.margin_m);
  strnav::vehicle::Pose2 pose{2.0, 3.0, 0.0};
  strnav::navigation::Navigator nav(config, map, pose);
  nav.SetGoals({{15.0, 3.0}});
  double v = 0.0, steer = 0.0;
  const double dt = 1.0 / config.vehicle.control_rate_hz;
  for (int k = 0; k < 3000 && !nav.finished(); ++k) {
    strnav::navigation::TickInput in;
    in.t_s = k * dt;
    in.speed_mps = v;
    in.steer_rad = steer;
    in.pose = pose;
    const strnav::navigation::TickOutput out = nav.Tick(in);
    for (const auto& e : out.events) std::printf("[%5.1f s] %s\n", e.t_s, e.text.c_str());
    v = out.v_mps;
    steer = out.steer_rad;
    pose = strnav::vehicle::KinematicStep(config.vehicle.ackermann, pose, v, steer, dt);
  }
  const double d = std::hypot(pose.x_m - 15.0, pose.y_m - 3.0);
  std::printf("navigator %s, %.2f m from the goal\n", nav.finished() ? "finished" : "running", d);
  return nav.finished() && d < 0.5 ? 0 : 1;
}
