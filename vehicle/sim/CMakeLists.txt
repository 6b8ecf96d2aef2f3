# strnav::sim — the simulator standing in for Gazebo: the 3D world and its ray casting,
# sensor models, scenarios, the simulator, bag recording (the only file of it that
# includes ROS headers is src/bag_recorder.cc), the world from an occupancy grid.
strnav_add_module(sim
  SOURCES src/world.cc src/sensors.cc src/simulator.cc src/scenario.cc src/bag_recorder.cc
          src/scene_from_grid.cc
  PUBLIC_DEPS strnav::common strnav::model strnav::planning
  PRIVATE_DEPS yaml-cpp fmt::fmt $<BUILD_INTERFACE:strnav_rosbag>)
