# strnav::navigation — the navigator: the robot's decisions, one call per control tick
# (goals and legs, planning with its fallback ladder, manoeuvres, the reference,
# avoidance and the protective stop, tracking, localization), with no simulator and no
# middleware inside. The strnav CLI's simulation harness and the ROS node are its
# clients.
strnav_add_module(navigation
  SOURCES src/navigator.cc
  PUBLIC_DEPS strnav::control strnav::planning strnav::estimation strnav::model
              strnav::common Eigen3::Eigen
  PRIVATE_DEPS fmt::fmt)
