<launch>
  <!-- The report's line formation with the simulator and every robot-side node:
       roslaunch formation_stabilization line.launch [seed:=N] [real_time_factor:=F] [config:=FILE]
       [record:=true bag:=FILE] [sim:=headless|turtlesim] [respawn:=true] -->
  <arg name="config" default="$(find formation_stabilization)/config/default.yaml"/>
  <arg name="seed" default="0"/>
  <arg name="real_time_factor" default="1.0"/>
  <arg name="record" default="false"/>
  <arg name="bag" default="$(env HOME)/.ros/line.bag"/>
  <arg name="sim" default="headless"/>
  <arg name="snapshot_path" default="$(env HOME)/.ros/line.png"/>
  <arg name="respawn" default="false"/>
  <include file="$(find formation_stabilization)/launch/formation.launch" pass_all_args="true">
    <arg name="formation" value="line"/>
  </include>
</launch>
