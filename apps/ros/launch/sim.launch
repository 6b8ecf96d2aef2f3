<!-- The simulated robot over ROS: strnav_sim_node (the simulator, /clock, the sensors
     and the map) and strnav_node (the navigator) on simulated time. The mission is
     `strnav demo`'s (its start and goals are given to strnav_node here, as a robot's
     operator would); `sim_args` takes any option of strnav_sim_node (its help lists them)
     (another map, start and goals, profile, pedestrians, faults, seed). The run ends
     when the mission does; the demo's outputs are written to `out`. -->
<launch>
  <arg name="out" default="out/ros_demo" />
  <arg name="sim_args" default="" />
  <arg name="initial_pose" default="[16, 9, 0]" />
  <arg name="goals" default="[[44, 10], [45, 28], [15, 30], [10, 14]]" />
  <param name="/use_sim_time" value="true" />
  <node pkg="strnav" type="strnav_node" name="strnav_node" output="screen" required="true">
    <param name="config" value="$(find strnav)/configs/navigator_sim.yaml" />
    <rosparam param="initial_pose" subst_value="true">$(arg initial_pose)</rosparam>
    <rosparam param="goals" subst_value="true">$(arg goals)</rosparam>
  </node>
  <node pkg="strnav" type="strnav_sim_node" name="strnav_sim_node" output="screen"
        required="true" args="--out $(arg out) $(arg sim_args)" />
</launch>
