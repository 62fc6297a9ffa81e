<launch>
  <!-- The report's line formation with the simulator and every robot-side node:
       roslaunch formation_stabilization line.launch [seed:=N] [real_time_factor:=F] [config:=FILE]
       [record:=true bag:=FILE] [sim:=headless|turtlesim] [respawn:=true] [lossy:=true drop:=P max_delay:=S]
       [safety:=true|false] [safety_distance:=M] -->
  <arg name="config" default="$(find formation_stabilization)/config/default.yaml"/>
  <arg name="seed" default="0"/>
  <arg name="real_time_factor" default="1.0"/>
  <arg name="record" default="false"/>
  <arg name="bag" default="$(env HOME)/.ros/line.bag"/>
  <arg name="sim" default="headless"/>
  <arg name="snapshot_path" default="$(env HOME)/.ros/line.png"/>
  <arg name="respawn" default="false"/>
  <arg name="lossy" default="false"/>      <!-- lose drop of the robot poses, delay the rest up to max_delay s -->
  <arg name="drop" default="0.2"/>
  <arg name="max_delay" default="0.3"/>
  <arg name="safety" default="false"/>            <!-- the safety_filter on every cmd_vel -->
  <arg name="safety_distance" default="0.5"/>    <!-- m between centres -->
  <include file="$(find formation_stabilization)/launch/formation.launch" pass_all_args="true">
    <arg name="formation" value="line"/>
  </include>
</launch>
