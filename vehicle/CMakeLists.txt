# strnav::vehicle — vehicle models, simulator, tracking controllers.
find_package(yaml-cpp REQUIRED)
strnav_add_module(vehicle
  SOURCES src/ackermann.cc src/vehicle_config.cc src/models.cc src/plant.cc
          src/world.cc src/sensors.cc src/simulator.cc src/scenario.cc
          src/bag_recorder.cc src/reference.cc src/tracking_base.cc src/agmpc.cc
          src/agmpc_nlp.cc src/closed_loop.cc src/command_limits.cc src/tuning.cc
          src/path_follower.cc src/tracking_floor.cc
  PUBLIC_DEPS strnav::optimization
  PRIVATE_DEPS yaml-cpp $<BUILD_INTERFACE:strnav_rosbag>)
