<launch>
  <!-- The report's test series 2: square, then the top-left turtle is driven away and the others keep the formation.
       roslaunch launch/series2.launch [seed:=N (default 2)] [real_time_factor:=F] [record:=true bag:=FILE]
       [exit_when_done:=false] and every arg of formation.launch (see the README). -->
  <include file="$(find formation_stabilization)/launch/series.launch" pass_all_args="true">
    <arg name="series" value="2"/>
  </include>
</launch>
