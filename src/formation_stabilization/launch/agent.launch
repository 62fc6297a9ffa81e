<launch>
  <!-- The robot-side nodes of one agent, in its namespace: pose_conv turns the simulator's (or
       the localization's) pose into robot_pose, first_turn_then_move drives to the goal. -->
  <arg name="agent"/>
  <arg name="respawn" default="false"/>
  <group ns="$(arg agent)">
    <node pkg="pose_conv" type="pose_conv_node" name="pose_conv" respawn="$(arg respawn)"/>
    <node pkg="first_turn_then_move" type="first_turn_then_move_node" name="first_turn_then_move"
          respawn="$(arg respawn)"/>
  </group>
</launch>
