# strnav::tuning — the derivative-free search over a controller's parameters and the
# open-loop floor of the tracking error.
strnav_add_module(tuning
  SOURCES src/tuning.cc src/tracking_floor.cc
  PUBLIC_DEPS strnav::control
  PRIVATE_DEPS strnav::common yaml-cpp fmt::fmt)
