<launch>
  <!-- The robot-side nodes of one agent, in its namespace: pose_conv turns the simulator's (or
       the localization's) pose into robot_pose, first_turn_then_move drives to the goal.
       lossy:=true puts a lossy_relay between pose_conv and robot_pose's subscribers;
       safety:=robot (or true) puts this robot's own safety filter between its controller
       (cmd_vel_wanted) and cmd_vel, its neighbours from /team_poses; safety:=central makes the
       controller publish cmd_vel_wanted, which the central safety_filter turns into cmd_vel
       (formation.launch starts it).
       distributed:=true adds this agent's formation_agent, which computes its own goal from its
       neighbours' robot_pose; agent_params (YAML: neighbours, h, rate, ... of this agent only)
       configures it (launch_agents cuts it out of the config).
       one_process:=true: neither pose_conv nor first_turn_then_move is started here (the one
       robot_nodes process hosts every agent's, robot_nodes.launch, with the same remaps), but
       their parameters are set here all the same, where both kinds read them. -->
  <arg name="agent"/>
  <arg name="respawn" default="false"/>
  <arg name="lossy" default="false"/>
  <arg name="drop" default="0.2"/>
  <arg name="max_delay" default="0.3"/>
  <arg name="seed" default="0"/>
  <arg name="safety" default="false"/>   <!-- robot (or true) | central | false -->
  <arg name="safety_mode" value="$(eval 'robot' if str(arg('safety')).lower() in ('true', '1', 'robot') else ('false' if str(arg('safety')).lower() in ('false', '0') else str(arg('safety'))))"/>
  <arg name="robot_safety" value="$(eval str(arg('safety')).lower() in ('true', '1', 'robot'))"/>
  <arg name="central_safety" value="$(eval str(arg('safety')).lower() == 'central')"/>
  <arg name="any_safety" value="$(eval str(arg('safety')).lower() not in ('false', '0'))"/>
  <arg name="safety_distance" default="0.5"/>
  <arg name="distributed" default="false"/>
  <arg name="agent_params" default="{}"/>
  <arg name="jitter" default="0.0"/>      <!-- the agent's period is 1/rate times U(1 - jitter, 1 + jitter) -->
  <arg name="coordinator" default="/formation_stabilization"/>   <!-- whose active_formation it follows -->
  <arg name="one_process" default="false"/>
  <arg name="workspace"/>   <!-- the arena [xmin, ymin, xmax, ymax], m (launch_agents: the config's) -->
  <arg name="base" default="ideal"/>   <!-- ideal | turtlebot2 | turtlebot3: the controller's and the filter's caps (config/base/) -->
  <!-- a lab's robots: the localization's geometry_msgs/PoseStamped topic (motion capture:
       /vrpn_client_node/turtle0/pose; launch_agents replaces {agent} with the agent's name),
       relayed to robot_pose (topic_tools relay) in place of pose_conv; empty: pose_conv turns
       the simulator's turtlesim-like pose into robot_pose. Its frame must be the nodes'
       frame_id (world) -->
  <arg name="localization" default=""/>
  <!-- the base's velocity topic, relative to the agent's namespace (a TurtleBot 2:
       mobile_base/commands/velocity): the last layer's output (this robot's own filter, or its
       controller without one; with safety:=central a relay from cmd_vel) -->
  <arg name="base_cmd_vel" default="cmd_vel"/>
  <arg name="separate" value="$(eval not one_process)"/>
  <arg name="robot_pose_out" value="$(eval 'robot_pose_sent' if lossy else 'robot_pose')"/>   <!-- where the localization goes -->
  <group ns="$(arg agent)">
    <node if="$(eval separate and localization == '')" pkg="pose_conv" type="pose_conv_node" name="pose_conv" respawn="$(arg respawn)">
      <remap if="$(arg lossy)" from="robot_pose" to="robot_pose_sent"/>
    </node>
    <node if="$(eval localization != '')" pkg="topic_tools" type="relay" name="localization_relay"
          args="$(arg localization) $(arg robot_pose_out)" respawn="$(arg respawn)"/>
    <node if="$(arg lossy)" pkg="formation_testbed" type="lossy_relay" name="lossy_relay"
          respawn="$(arg respawn)">
      <remap from="in" to="robot_pose_sent"/>
      <remap from="out" to="robot_pose"/>
      <param name="drop" value="$(arg drop)"/>
      <param name="max_delay" value="$(arg max_delay)"/>
      <param name="seed" value="$(arg seed)"/>
    </node>
    <node if="$(arg separate)" pkg="first_turn_then_move" type="first_turn_then_move_node" name="first_turn_then_move"
          respawn="$(arg respawn)">
      <remap if="$(arg any_safety)" from="cmd_vel" to="cmd_vel_wanted"/>
      <remap unless="$(arg any_safety)" from="cmd_vel" to="$(arg base_cmd_vel)"/>
    </node>
    <node if="$(eval arg('robot_safety') and not arg('one_process'))" pkg="formation_safety"
          type="robot_safety_filter" name="safety_filter" respawn="$(arg respawn)">
      <remap from="team_poses" to="/team_poses"/>
      <remap from="cmd_vel" to="$(arg base_cmd_vel)"/>
    </node>
    <node if="$(eval central_safety and base_cmd_vel != 'cmd_vel')" pkg="topic_tools" type="relay"
          name="base_relay" args="cmd_vel $(arg base_cmd_vel)" respawn="$(arg respawn)"/>
    <!-- the robot's filter's parameters, read by the node above or, one_process:=true, by robot_nodes -->
    <group if="$(arg robot_safety)" ns="safety_filter">
      <rosparam subst_value="true">workspace: $(arg workspace)</rosparam>
      <param name="safety_distance" value="$(arg safety_distance)"/>
      <rosparam if="$(eval arg('base') != 'ideal')" command="load" file="$(find formation_bringup)/config/base/$(arg base).yaml"/>
    </group>
    <node if="$(arg distributed)" pkg="formation_stabilization" type="formation_agent" name="formation_agent"
          respawn="$(arg respawn)">
      <remap from="active_formation" to="$(arg coordinator)/active_formation"/>
      <remap from="paused" to="$(arg coordinator)/paused"/>
      <rosparam subst_value="true">workspace: $(arg workspace)</rosparam>
      <rosparam subst_value="true">$(arg agent_params)</rosparam>
      <param name="jitter" value="$(arg jitter)"/>
    </node>
    <!-- the arena: a goal beyond it is not followed -->
    <rosparam ns="first_turn_then_move" subst_value="true">workspace: $(arg workspace)</rosparam>
    <!-- the caps follow the base: a Burger is not asked for more than it gives (ideal loads
         nothing: the nodes' own defaults, and a robot's own cap set beside the launch stays) -->
    <rosparam if="$(eval arg('base') != 'ideal')" ns="first_turn_then_move" command="load" file="$(find formation_bringup)/config/base/$(arg base).yaml"/>
  </group>
</launch>
