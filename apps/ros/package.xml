<?xml version="1.0"?>
<!-- The ROS 1 package manifest of strnav: roslaunch finds strnav_node, strnav_sim_node
     and the launch files through it (installed in share/strnav, executables in
     lib/strnav; the build tree has the same layout in build/ros). -->
<package format="2">
  <name>strnav</name>
  <version>0.1.0</version>
  <description>The navigation stack of the STR robot: planning, A-GMPC tracking, dual-layer localization, and a simulator standing in for Gazebo.</description>
  <maintainer email="strnav@localhost">strnav developers</maintainer>
  <license>MIT</license>
  <depend>roscpp</depend>
  <depend>tf2_ros</depend>
  <depend>nav_msgs</depend>
  <depend>sensor_msgs</depend>
  <depend>geometry_msgs</depend>
  <depend>diagnostic_msgs</depend>
</package>
