<!-- The headless simulator alone. With sim_time:=true it owns /clock and runs real_time_factor
     times faster than real time (0 = as fast as it can). base:=turtlebot2|turtlebot3: that
     robot's base and a motion capture's poses (headless_turtlesim.bases); ideal: turtlesim. -->
<launch>
  <arg name="sim_time" default="false"/>
  <arg name="real_time_factor" default="1.0"/>
  <arg name="base" default="ideal"/>
  <param name="/use_sim_time" value="$(arg sim_time)"/>
  <node pkg="headless_turtlesim" type="turtlesim_node" name="turtlesim" output="screen">
    <param name="real_time_factor" value="$(arg real_time_factor)"/>
    <param name="base" value="$(arg base)"/>
  </node>
</launch>
