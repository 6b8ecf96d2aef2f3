# strnav::model — Ackermann geometry, the kinematic and dynamic bicycle, actuators,
# the plant and its profiles, the vehicle config, SE(2) reference trajectories.
strnav_add_module(model
  SOURCES src/ackermann.cc src/vehicle_config.cc src/models.cc src/plant.cc src/reference.cc
  PUBLIC_DEPS strnav::common Eigen3::Eigen)
