<launch>
  <!-- one_process:=true: every agent's pose_conv and first_turn_then_move in one process, the
       robot_nodes node (launch_agents includes this once; agent.launch then starts neither node
       but still sets their parameters under /<agent>/pose_conv and /<agent>/first_turn_then_move).
       The remaps are agent.launch's, for every agent at once. -->
  <arg name="agents"/>                    <!-- YAML list of agent names -->
  <arg name="respawn" default="false"/>
  <arg name="lossy" default="false"/>     <!-- pose_conv publishes robot_pose_sent, as in agent.launch -->
  <arg name="safety" default="false"/>    <!-- robot | central | false: the controllers publish cmd_vel_wanted unless false, as in agent.launch; robot: each agent's own filter in this process -->
  <arg name="safety_mode" value="$(eval 'robot' if str(arg('safety')).lower() in ('true', '1', 'robot') else ('false' if str(arg('safety')).lower() in ('false', '0') else str(arg('safety'))))"/>
  <arg name="robot_safety" value="$(eval str(arg('safety')).lower() in ('true', '1', 'robot'))"/>
  <arg name="central_safety" value="$(eval str(arg('safety')).lower() == 'central')"/>
  <arg name="any_safety" value="$(eval str(arg('safety')).lower() not in ('false', '0'))"/>
  <arg name="localization" default=""/>   <!-- as agent.launch's: set, no pose_conv is hosted (agent.launch relays the localization to robot_pose) -->
  <arg name="base_cmd_vel" default="cmd_vel"/>   <!-- as agent.launch's: the bases' velocity topic -->
  <arg name="tick" default=""/>   <!-- shared | per_agent (formation_bringup.robot_nodes); empty: leave ~tick as it is (shared) -->
  <arg name="pose_source" default="pose"/>   <!-- pose | team_poses: what feeds the hosted pose_convs (formation_bringup.robot_nodes ~pose_source) -->
  <!-- pose_source team_poses: also every robot_pose of a period in one formation_msgs/TeamPoses on
       this topic, for the nodes that read all of them (formation.launch decides, and gives the
       same topic to its formation node and emergency stop); empty: none -->
  <arg name="robot_poses" default=""/>
  <!-- the commands of each tick in one formation_msgs/TeamCommands on this topic, for the
       headless simulator (formation.launch decides); empty: each robot's cmd_vel only -->
  <arg name="team_cmd_vel" default=""/>
  <!-- the goals' lockstep: the formation node's answers to each robot_poses on this topic
       (formation.launch decides); empty: each controller takes its latest goal message -->
  <arg name="team_goals" default=""/>
  <arg name="name" default="robot_nodes"/>   <!-- the node's name: robot_nodes, or robot_nodes_2, ... with robot_processes:=N -->
  <node pkg="formation_bringup" type="robot_nodes" name="$(arg name)" respawn="$(arg respawn)">
    <rosparam param="agents" subst_value="true">$(arg agents)</rosparam>
    <rosparam if="$(arg lossy)" param="pose_conv_remap">{robot_pose: robot_pose_sent}</rosparam>
    <rosparam if="$(arg any_safety)" param="first_turn_then_move_remap">{cmd_vel: cmd_vel_wanted}</rosparam>
    <rosparam if="$(eval not any_safety and base_cmd_vel != 'cmd_vel')" param="first_turn_then_move_remap" subst_value="true">{cmd_vel: $(arg base_cmd_vel)}</rosparam>
    <param name="pose_conv" value="$(eval localization == '')"/>
    <param name="base_cmd_vel" value="$(arg base_cmd_vel)"/>
    <param name="safety" value="$(arg safety_mode)"/>
    <param name="pose_source" value="$(arg pose_source)"/>
    <param name="robot_poses" value="$(arg robot_poses)"/>
    <param name="team_cmd_vel" value="$(arg team_cmd_vel)"/>
    <param name="team_goals" value="$(arg team_goals)"/>
    <param if="$(eval tick != '')" name="tick" value="$(arg tick)"/>
  </node>
</launch>
