<launch>
  <!-- one_process:=true: every agent's pose_conv and first_turn_then_move in one process, the
       robot_nodes node (launch_agents includes this once; agent.launch then starts neither node
       but still sets their parameters under /<agent>/pose_conv and /<agent>/first_turn_then_move).
       The remaps are agent.launch's, for every agent at once. -->
  <arg name="agents"/>                    <!-- YAML list of agent names -->
  <arg name="respawn" default="false"/>
  <arg name="lossy" default="false"/>     <!-- pose_conv publishes robot_pose_sent, as in agent.launch -->
  <arg name="safety" default="false"/>    <!-- the controllers publish cmd_vel_wanted, as in agent.launch -->
  <arg name="tick" default=""/>   <!-- shared | per_agent (formation_bringup.robot_nodes); empty: leave ~tick as it is (shared) -->
  <node pkg="formation_bringup" type="robot_nodes" name="robot_nodes" respawn="$(arg respawn)">
    <rosparam param="agents" subst_value="true">$(arg agents)</rosparam>
    <rosparam if="$(arg lossy)" param="pose_conv_remap">{robot_pose: robot_pose_sent}</rosparam>
    <rosparam if="$(arg safety)" param="first_turn_then_move_remap">{cmd_vel: cmd_vel_wanted}</rosparam>
    <param if="$(eval tick != '')" name="tick" value="$(arg tick)"/>
  </node>
</launch>
