<launch>
  <!-- The report's test series 3: line, then rotated 90 degrees counter-clockwise.
       roslaunch launch/series3.launch [seed:=N (default 3)] [real_time_factor:=F] [record:=true bag:=FILE]
       [exit_when_done:=false] and every arg of formation.launch (see the README). -->
  <include file="$(find formation_stabilization)/launch/series.launch" pass_all_args="true">
    <arg name="series" value="3"/>
  </include>
</launch>
