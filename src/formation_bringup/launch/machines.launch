<launch>
  <!-- The report's four TurtleBots, each robot's nodes on its own computer (ROS 1's own
       multi-machine roslaunch: ssh to each robot, the env-loader sets up its environment).
       Run on the lab computer, which holds the master and the coordinator:
         export ROS_IP=<lab address>    # reachable from every robot
         roslaunch formation_bringup machines.launch robot0:=tb0.local ... user:=turtlebot
       Needs on every robot: this workspace built at the same path (or ROBOT_WS set in the
       robot's ~/.ssh/environment), the robot's host key in the lab's known_hosts, key-based ssh
       login for `user`, and a localization that publishes robot_pose (or pose_conv on pose).
       Each robot is given only its row of the config (neighbours and weights), as robot.launch
       says; the formation comes from the coordinator. No simulator, wall time. -->
  <arg name="robot0" default="turtlebot0"/>
  <arg name="robot1" default="turtlebot1"/>
  <arg name="robot2" default="turtlebot2"/>
  <arg name="robot3" default="turtlebot3"/>
  <arg name="user" default="turtlebot"/>
  <arg name="env_loader" default="$(find formation_bringup)/scripts/robot_env.sh"/>
  <arg name="config" default="$(find formation_bringup)/config/default.yaml"/>
  <arg name="formation" default="square"/>
  <arg name="jitter" default="0.0"/>
  <arg name="pose_conv" default="true"/>
  <arg name="base" default="ideal"/>   <!-- the robots' base (turtlebot2, turtlebot3): the caps follow it -->

  <param name="/use_sim_time" value="false"/>
  <machine name="lab" address="localhost" default="true"/>
  <node pkg="formation_stabilization" type="formation_coordinator" name="formation_stabilization"
        output="screen" required="true">
    <rosparam command="load" file="$(arg config)"/>
    <param name="formation" value="$(arg formation)"/>
  </node>

  <!-- The rows of config/default.yaml (the report's A: 1/3 off the diagonal). For another
       config, print each agent's row with
         rosrun formation_stabilization agent_params CONFIG.yaml AGENT -->
  <group ns="turtle0">
    <machine name="turtle0" address="$(arg robot0)" user="$(arg user)" env-loader="$(arg env_loader)" default="true"/>
    <include file="$(find formation_bringup)/launch/robot.launch">
      <arg name="neighbours" value="{turtle1: 0.3333333333333333, turtle2: 0.3333333333333333, turtle3: 0.3333333333333333}"/>
      <arg name="jitter" value="$(arg jitter)"/>
      <arg name="pose_conv" value="$(arg pose_conv)"/>
      <arg name="base" value="$(arg base)"/>
    </include>
  </group>
  <group ns="turtle1">
    <machine name="turtle1" address="$(arg robot1)" user="$(arg user)" env-loader="$(arg env_loader)" default="true"/>
    <include file="$(find formation_bringup)/launch/robot.launch">
      <arg name="neighbours" value="{turtle0: 0.3333333333333333, turtle2: 0.3333333333333333, turtle3: 0.3333333333333333}"/>
      <arg name="jitter" value="$(arg jitter)"/>
      <arg name="pose_conv" value="$(arg pose_conv)"/>
      <arg name="base" value="$(arg base)"/>
    </include>
  </group>
  <group ns="turtle2">
    <machine name="turtle2" address="$(arg robot2)" user="$(arg user)" env-loader="$(arg env_loader)" default="true"/>
    <include file="$(find formation_bringup)/launch/robot.launch">
      <arg name="neighbours" value="{turtle0: 0.3333333333333333, turtle1: 0.3333333333333333, turtle3: 0.3333333333333333}"/>
      <arg name="jitter" value="$(arg jitter)"/>
      <arg name="pose_conv" value="$(arg pose_conv)"/>
      <arg name="base" value="$(arg base)"/>
    </include>
  </group>
  <group ns="turtle3">
    <machine name="turtle3" address="$(arg robot3)" user="$(arg user)" env-loader="$(arg env_loader)" default="true"/>
    <include file="$(find formation_bringup)/launch/robot.launch">
      <arg name="neighbours" value="{turtle0: 0.3333333333333333, turtle1: 0.3333333333333333, turtle2: 0.3333333333333333}"/>
      <arg name="jitter" value="$(arg jitter)"/>
      <arg name="pose_conv" value="$(arg pose_conv)"/>
      <arg name="base" value="$(arg base)"/>
    </include>
  </group>
</launch>
