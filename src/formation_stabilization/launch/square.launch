<launch>
  <!-- The report's square formation with the simulator and every robot-side node:
       roslaunch formation_stabilization square.launch [seed:=N] [real_time_factor:=F] [config:=FILE]
       [record:=true bag:=FILE] [sim:=headless|turtlesim] [respawn:=true] [lossy:=true drop:=P max_delay:=S]
       [safety:=true|false] [safety_distance:=M]; every arg is formation.launch's (see the README). -->
  <include file="$(find formation_stabilization)/launch/formation.launch" pass_all_args="true">
    <arg name="formation" value="square"/>
  </include>
</launch>
