<launch>
  <!-- The report's square formation with the simulator and every robot-side node:
       roslaunch formation_stabilization square.launch [seed:=N] [real_time_factor:=F] [config:=FILE]
       [record:=true bag:=FILE] [sim:=headless|turtlesim] [respawn:=true] -->
  <arg name="config" default="$(find formation_stabilization)/config/default.yaml"/>
  <arg name="seed" default="0"/>
  <arg name="real_time_factor" default="1.0"/>
  <arg name="record" default="false"/>
  <arg name="bag" default="$(env HOME)/.ros/square.bag"/>
  <arg name="sim" default="headless"/>
  <arg name="snapshot_path" default="$(env HOME)/.ros/square.png"/>
  <arg name="respawn" default="false"/>
  <include file="$(find formation_stabilization)/launch/formation.launch" pass_all_args="true">
    <arg name="formation" value="square"/>
  </include>
</launch>
