<launch>
  <!-- The report's test series 1: square, then the line.
       roslaunch launch/series1.launch [seed:=N (default 1)] [real_time_factor:=F] [record:=true bag:=FILE]
       [exit_when_done:=false] and every arg of formation.launch (see the README). -->
  <include file="$(find formation_stabilization)/launch/series.launch" pass_all_args="true">
    <arg name="series" value="1"/>
  </include>
</launch>
