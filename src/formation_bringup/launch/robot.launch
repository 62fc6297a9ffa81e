<launch>
  <!-- One robot's own nodes in distributed mode, for running on the robot itself: pose_conv,
       first_turn_then_move and its formation_agent. No group: the namespace is the robot's,
       from ROS_NAMESPACE (ROS_NAMESPACE=/turtle0 roslaunch formation_bringup robot.launch
       neighbours:="{turtle1: 0.333, turtle2: 0.333, turtle3: 0.333}") or from an including
       <group ns="turtle0"> (machines.launch). The robot knows only its own row of the config:
       its neighbours and their weights, h and its timing; the formation itself comes from the
       coordinator's latched active_formation. safety:=robot (the default) puts the robot's own
       safety filter between its controller and its base, its neighbours from /team_poses (the
       lab's localization, or formation_safety's team_poses node, publishes it). -->
  <arg name="neighbours"/>                           <!-- YAML map {name: a_ij > 0}: this robot's row of A -->
  <arg name="agent" default=""/>                     <!-- default: the last part of the namespace -->
  <arg name="h" default="0.25"/>
  <arg name="rate" default="10.0"/>
  <arg name="jitter" default="0.0"/>
  <arg name="stale_timeout" default="2.0"/>
  <arg name="frame_id" default="world"/>
  <arg name="coordinator" default="/formation_stabilization"/>
  <arg name="respawn" default="false"/>
  <arg name="pose_conv" default="true"/>             <!-- false: the localization publishes robot_pose itself -->
  <!-- the arena [xmin, ymin, xmax, ymax], m: the config's workspace (agent_params prints it);
       the default is turtlesim's world, the simulator's arena -->
  <arg name="workspace" default="[0.0, 0.0, 11.088889, 11.088889]"/>
  <arg name="safety" default="robot"/>   <!-- robot (or true): this robot's own filter; central or false: none here -->
  <arg name="safety_mode" value="$(eval 'robot' if str(arg('safety')).lower() in ('true', '1', 'robot') else ('false' if str(arg('safety')).lower() in ('false', '0') else str(arg('safety'))))"/>
  <arg name="robot_safety" value="$(eval str(arg('safety')).lower() in ('true', '1', 'robot'))"/>
  <arg name="central_safety" value="$(eval str(arg('safety')).lower() == 'central')"/>
  <arg name="any_safety" value="$(eval str(arg('safety')).lower() not in ('false', '0'))"/>
  <arg name="safety_distance" default="0.5"/>
  <arg name="base" default="ideal"/>   <!-- ideal | turtlebot2 | turtlebot3: the controller's and the filter's caps follow the robot's base (config/base/) -->
  <!-- the localization's geometry_msgs/PoseStamped topic (motion capture:
       /vrpn_client_node/turtle0/pose; {agent} is replaced by the agent arg), relayed to
       robot_pose (topic_tools relay) in place of pose_conv; empty: pose_conv (or, pose_conv:=false,
       whatever publishes robot_pose itself). Its frame must be frame_id -->
  <arg name="localization" default=""/>
  <!-- the base's velocity topic, relative to the robot's namespace (a TurtleBot 2:
       mobile_base/commands/velocity): the last layer's output (the robot's own filter, or the
       controller without one; with safety:=central a relay from cmd_vel) -->
  <arg name="base_cmd_vel" default="cmd_vel"/>
  <arg name="localization_topic" value="$(eval localization.replace('{agent}', agent))"/>
  <node if="$(eval pose_conv and localization == '')" pkg="pose_conv" type="pose_conv_node" name="pose_conv" respawn="$(arg respawn)">
    <param name="frame_id" value="$(arg frame_id)"/>
  </node>
  <node pkg="first_turn_then_move" type="first_turn_then_move_node" name="first_turn_then_move"
        respawn="$(arg respawn)">
    <param name="frame_id" value="$(arg frame_id)"/>
    <!-- a goal beyond the arena is not followed -->
    <rosparam subst_value="true">workspace: $(arg workspace)</rosparam>
    <rosparam if="$(eval arg('base') != 'ideal')" command="load" file="$(find formation_bringup)/config/base/$(arg base).yaml"/>
    <remap if="$(arg any_safety)" from="cmd_vel" to="cmd_vel_wanted"/>
    <remap unless="$(arg any_safety)" from="cmd_vel" to="$(arg base_cmd_vel)"/>
  </node>
  <node if="$(eval localization != '')" pkg="topic_tools" type="relay" name="localization_relay"
        args="$(arg localization_topic) robot_pose" respawn="$(arg respawn)"/>
  <node if="$(eval central_safety and base_cmd_vel != 'cmd_vel')" pkg="topic_tools" type="relay"
        name="base_relay" args="cmd_vel $(arg base_cmd_vel)" respawn="$(arg respawn)"/>
  <node if="$(arg robot_safety)" pkg="formation_safety" type="robot_safety_filter"
        name="safety_filter" respawn="$(arg respawn)">
    <remap from="team_poses" to="/team_poses"/>
    <remap from="cmd_vel" to="$(arg base_cmd_vel)"/>
    <rosparam subst_value="true">workspace: $(arg workspace)</rosparam>
    <param name="safety_distance" value="$(arg safety_distance)"/>
    <param name="frame_id" value="$(arg frame_id)"/>
    <rosparam if="$(eval arg('base') != 'ideal')" command="load" file="$(find formation_bringup)/config/base/$(arg base).yaml"/>
  </node>
  <node pkg="formation_stabilization" type="formation_agent" name="formation_agent" respawn="$(arg respawn)">
    <remap from="active_formation" to="$(arg coordinator)/active_formation"/>
    <remap from="paused" to="$(arg coordinator)/paused"/>
    <param if="$(eval arg('agent') != '')" name="agent" value="$(arg agent)"/>
    <rosparam subst_value="true">neighbours: $(arg neighbours)</rosparam>
    <param name="h" value="$(arg h)"/>
    <param name="rate" value="$(arg rate)"/>
    <param name="jitter" value="$(arg jitter)"/>
    <param name="stale_timeout" value="$(arg stale_timeout)"/>
    <param name="frame_id" value="$(arg frame_id)"/>
    <rosparam subst_value="true">workspace: $(arg workspace)</rosparam>
  </node>
</launch>
