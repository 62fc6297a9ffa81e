<launch>
  <!-- One of the report's test series (section 4.4): the whole system of formation.launch,
       starting in the series' first formation, and the scenario node that carries out its steps,
       logs each one and a PASS/FAIL summary on /scenario/events and then (exit_when_done:=true,
       the default) ends the launch. launch/series{1,2,3}.launch set series:=N; every other arg
       is formation.launch's (listed by roslaunch with its ros-args option on formation.launch).
       The steps and the series' formations are formation_testbed.series.SERIES. -->
  <arg name="series"/>
  <arg name="seed" default="$(arg series)"/>
  <arg name="bag" default="$(env HOME)/.ros/series$(arg series).bag"/>
  <arg name="snapshot_path" default="$(env HOME)/.ros/series$(arg series).png"/>
  <arg name="record" default="false"/>
  <arg name="exit_when_done" default="true"/>
  <include file="$(find formation_bringup)/launch/formation.launch" pass_all_args="true">
    <!-- the series' first formation (SERIES[n].first): series 3 starts in the line -->
    <arg name="formation" value="$(eval 'line' if str(arg('series')) == '3' else 'square')"/>
  </include>
  <node pkg="formation_testbed" type="scenario" name="scenario" output="screen"
        required="$(arg exit_when_done)">
    <param if="$(arg record)" name="params_out" value="$(arg bag).yaml"/>
    <param name="series" value="$(arg series)"/>
  </node>
</launch>
