<launch>
  <!-- The report's test series 3: the line Z2, then the formation is rotated 90 degrees counter-clockwise.
       roslaunch launch/series3.launch [seed:=N] [real_time_factor:=F] [record:=true bag:=FILE]
       [safety:=true|false] [safety_distance:=M]
       The scenario node carries out the steps, logs each one and a PASS/FAIL summary, and then
       (exit_when_done:=true, the default) ends the launch. -->
  <arg name="seed" default="3"/>
  <arg name="real_time_factor" default="1.0"/>
  <arg name="record" default="false"/>
  <arg name="bag" default="$(env HOME)/.ros/series3.bag"/>
  <arg name="sim" default="headless"/>
  <arg name="snapshot_path" default="$(env HOME)/.ros/series3.png"/>
  <arg name="exit_when_done" default="true"/>
  <arg name="safety" default="false"/>            <!-- the safety_filter on every cmd_vel -->
  <arg name="safety_distance" default="0.5"/>    <!-- m between centres -->
  <include file="$(find formation_stabilization)/launch/formation.launch">
    <arg name="formation" value="line"/>
    <arg name="seed" value="$(arg seed)"/>
    <arg name="real_time_factor" value="$(arg real_time_factor)"/>
    <arg name="record" value="$(arg record)"/>
    <arg name="bag" value="$(arg bag)"/>
    <arg name="sim" value="$(arg sim)"/>
    <arg name="snapshot_path" value="$(arg snapshot_path)"/>
    <arg name="safety" value="$(arg safety)"/>
    <arg name="safety_distance" value="$(arg safety_distance)"/>
  </include>
  <node pkg="formation_stabilization" type="scenario" name="scenario" output="screen"
        required="$(arg exit_when_done)">
    <param if="$(arg record)" name="params_out" value="$(arg bag).yaml"/>
    <param name="series" value="3"/>
  </node>
</launch>
