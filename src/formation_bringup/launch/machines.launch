<launch>
  <!-- Any config's team, each robot's nodes on its own computer (ROS 1's own multi-machine
       roslaunch: ssh to each robot, the env-loader sets up its environment there). Run on the
       lab computer, which holds the master, the coordinator and the team's poses:
         export ROS_IP=<lab address>    # one every robot can reach
         roslaunch formation_bringup machines.launch [config:=X.yaml] [hosts:=X.hosts.yaml]
       The hosts file (formation_bringup.hosts; default: X.hosts.yaml next to the config) says
       which computer (address, ssh user, workspace, ROS_IP) runs each agent; launch_machines
       writes one <machine> and one robot.launch per agent (roslaunch XML cannot loop), each
       robot given only its row of the config, and its own safety filter (safety:=robot).
       sim:=none (the default): the robots' own bases and localization, wall time.
       sim:=headless: the headless simulator on the lab computer owns /clock (the robots run on
       simulated time across the hosts) and does not wait for the robots' commands (pace 0: a
       robot on another host is a real robot, the world goes on without it); make test-hosts
       runs this across network namespaces. Every robot needs key-based ssh for its user, its
       host key in the lab's known_hosts and this workspace built (doc/hosts.md). -->
  <arg name="config" default="$(find formation_bringup)/config/default.yaml"/>
  <arg name="hosts" default="" doc="hosts file (agent: address, user, workspace, ros_ip); empty: CONFIG.hosts.yaml next to the config"/>
  <arg name="formation" default="" doc="the first formation; empty: the config's own"/>
  <arg name="sim" default="none" doc="none: the robots' own bases and localization, wall time; headless: the simulator on the lab computer, simulated time"/>
  <arg name="seed" default="0"/>
  <arg name="real_time_factor" default="1.0"/>
  <arg name="safety" default="robot" doc="robot: each robot's own filter, on the robot; central: one filter on the lab computer; false: none"/>
  <arg name="safety_mode" value="$(eval 'robot' if str(arg('safety')).lower() in ('true', '1', 'robot') else ('false' if str(arg('safety')).lower() in ('false', '0') else str(arg('safety'))))"/>
  <arg name="safety_distance" default="0.5"/>
  <arg name="jitter" default="0.0"/>
  <arg name="pose_conv" default="true" doc="false: the robots' localization publishes robot_pose"/>
  <arg name="base" default="ideal" doc="the robots' base (turtlebot2, turtlebot3): the caps follow it"/>
  <arg name="localization" default="" doc="every robot's localization, a PoseStamped topic with {agent} for its name (/vrpn_client_node/{agent}/pose), relayed to robot_pose on the robot; a host's own localization in the hosts file wins; empty: pose_conv"/>
  <arg name="base_cmd_vel" default="cmd_vel" doc="every robot's base velocity topic, relative to its namespace (mobile_base/commands/velocity); a host's own base_cmd_vel wins"/>
  <arg name="respawn" default="false"/>
  <arg name="env_loader" default="" doc="the env-loader on every robot without a workspace in the hosts file (an install space: PREFIX/lib/formation_bringup/robot_env.sh); empty: this workspace's scripts/robot_env.sh"/>
  <arg name="workspace" default="[0.0, 0.0, 11.088889, 11.088889]" doc="the arena when the config sets none"/>
  <arg name="estop_auto_release" default="false" doc="a stop the emergency_stop node tripped itself (a robot's localization silent) ends once every robot is seen again; false: it stays until released"/>
  <arg name="record" default="false"/>
  <arg name="bag" default="$(env HOME)/.ros/machines.bag"/>

  <!-- the lab's side with the simulator: formation.launch's simulator, spawner and coordinator,
       no robot-side nodes (they are the robots'), the world not waiting for them -->
  <include if="$(eval arg('sim') == 'headless')" file="$(find formation_bringup)/launch/formation.launch">
    <arg name="config" value="$(arg config)"/>
    <arg name="formation" value="$(eval arg('formation') or 'square')"/>   <!-- (formation.launch: for the default config only) -->
    <arg name="seed" value="$(arg seed)"/>
    <arg name="real_time_factor" value="$(arg real_time_factor)"/>
    <arg name="distributed" value="true"/>
    <arg name="robots" value="false"/>
    <arg name="pace" value="0.0"/>
    <arg name="safety" value="$(arg safety_mode)"/>
    <arg name="safety_distance" value="$(arg safety_distance)"/>
    <arg name="base" value="$(arg base)"/>
    <arg name="respawn" value="$(arg respawn)"/>
    <arg name="workspace" value="$(arg workspace)"/>
    <arg name="record" value="$(arg record)"/>
    <arg name="bag" value="$(arg bag)"/>
  </include>

  <!-- the emergency stop (formation.launch's with the simulator, below without) -->
  <param name="/emergency_stop/auto_release" value="$(arg estop_auto_release)"/>

  <!-- sim:=none: the lab computer's own nodes, wall time -->
  <group if="$(eval arg('sim') == 'none')">
    <param name="/use_sim_time" value="false"/>
    <node pkg="formation_stabilization" type="formation_coordinator" name="formation_stabilization"
          output="screen" required="true">
      <rosparam subst_value="true">workspace: $(arg workspace)</rosparam>
      <rosparam command="load" file="$(arg config)"/>
      <param if="$(eval arg('formation') != '')" name="formation" value="$(arg formation)"/>
      <param if="$(eval arg('safety_mode') != 'false')" name="safety_distance" value="$(arg safety_distance)"/>
    </node>
    <!-- the emergency stop (formation.launch's with the simulator): every robot's last layer listens -->
    <node pkg="formation_safety" type="emergency_stop" name="emergency_stop" output="screen" required="true">
      <param name="pose_timeout" value="1.0"/>
    </node>
    <!-- safety:=robot: every robot's filter takes its neighbours from /team_poses -->
    <node if="$(eval arg('safety_mode') == 'robot')" pkg="formation_safety" type="team_poses"
          name="team_poses" output="screen" respawn="$(arg respawn)"/>
    <node if="$(eval arg('safety_mode') == 'central')" pkg="formation_safety" type="safety_filter"
          name="safety_filter" output="screen" required="true">
      <param name="safety_distance" value="$(arg safety_distance)"/>
      <rosparam if="$(eval arg('base') != 'ideal')" command="load" file="$(find formation_bringup)/config/base/$(arg base).yaml"/>
    </node>
  </group>

  <!-- every robot's robot.launch on its own computer (one <machine> per agent of the config) -->
  <node pkg="formation_bringup" type="launch_machines" name="machines" required="true" output="screen"
        args="$(arg config) --hosts '$(arg hosts)' --env-loader '$(arg env_loader)' safety:=$(arg safety_mode) safety_distance:=$(arg safety_distance) jitter:=$(arg jitter) pose_conv:=$(arg pose_conv) base:=$(arg base) localization:='$(arg localization)' base_cmd_vel:=$(arg base_cmd_vel) respawn:=$(arg respawn) workspace:='$(arg workspace)'"/>
</launch>
