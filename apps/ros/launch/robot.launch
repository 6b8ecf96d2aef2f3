<!-- strnav_node on a real robot of the paper's kind: an Ackermann base publishing wheel
     odometry, an IMU and a 2D LiDAR, with the sensors' mounts in TF (from the robot's
     URDF through robot_state_publisher, or static transforms). The topics, frames
     and parameters are the table of docs/ros.md; remap here what the robot's drivers
     call otherwise. The command goes out on cmd_vel (v, omega) and
     cmd_steering_angle (delta, rad) for the base's driver. -->
<launch>
  <arg name="map" doc="map_server YAML of the site" />
  <arg name="config" default="$(find strnav)/configs/navigator_sim.yaml"
       doc="navigator YAML (strnav config describe navigator)" />
  <arg name="initial_pose" default="[0, 0, 0]" doc="[x, y, yaw] in the map frame; or publish /initialpose" />
  <arg name="goals" default="[]" doc="[[x, y], ...]; or publish /move_base_simple/goal" />
  <arg name="odom" default="odom" />
  <arg name="imu" default="imu/data" />
  <arg name="scan" default="scan" />
  <node pkg="strnav" type="strnav_node" name="strnav_node" output="screen" respawn="true">
    <param name="config" value="$(arg config)" />
    <param name="map_yaml" value="$(arg map)" />
    <rosparam param="initial_pose" subst_value="true">$(arg initial_pose)</rosparam>
    <rosparam param="goals" subst_value="true">$(arg goals)</rosparam>
    <remap from="odom" to="$(arg odom)" />
    <remap from="imu/data" to="$(arg imu)" />
    <remap from="scan" to="$(arg scan)" />
  </node>
</launch>
