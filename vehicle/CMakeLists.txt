# strnav::vehicle — vehicle models, simulator, tracking controllers.
strnav_add_module(vehicle
  SOURCES src/ackermann.cc
  PUBLIC_DEPS strnav::optimization)
