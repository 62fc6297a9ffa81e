<launch>
  <!-- The report's test series 3: line, then rotated 90 degrees counter-clockwise.
       roslaunch launch/series3.launch [seed:=N (default 3)] [real_time_factor:=F] [record:=true bag:=FILE]
       [exit_when_done:=false] and every arg of formation.launch (see the README). -->
  <!-- Every arg of formation.launch with its default and doc, declared here so that an <include>
       of this file may set any of them: written by tools/sync_launch_args.py, checked by make unit. -->
  <arg name="config" default="$(find formation_bringup)/config/default.yaml" doc="formation config (YAML of the formation node parameters); its own formation is then the active one"/>
  <arg name="seed" default="3" doc="random seed of the spawn positions"/>
  <arg name="real_time_factor" default="1.0" doc="simulated time speed of the headless simulator (0: as fast as it can)"/>
  <arg name="record" default="false" doc="record every agent pose, robot_pose, goal, cmd_vel, the shape error and the scenario events"/>
  <arg name="bag" default="$(env HOME)/.ros/series3.bag" doc="where record writes"/>
  <arg name="sim" default="headless" doc="headless (owns /clock), turtlesim (the real one, where installed; wall time) or none (no simulator, no spawner: the robots' own localization on each pose and their bases on each cmd_vel; wall time)"/>
  <arg name="snapshot_path" default="$(env HOME)/.ros/series3.png" doc="where the simulator snapshot service writes its PNG"/>
  <arg name="respawn" default="false" doc="roslaunch respawns the nodes that die, but not spawn_agents and the agents launcher (required) nor the recorder"/>
  <arg name="lossy" default="false" doc="put a lossy_relay in every agent robot_pose (drop and delay)"/>
  <arg name="drop" default="0.2" doc="lossy: share of robot poses lost"/>
  <arg name="max_delay" default="0.3" doc="lossy: largest delay of a robot pose, s"/>
  <arg name="safety" default="robot" doc="robot: a safety filter per robot beside its controller (true: the same); central: one filter for all; false: none, the report's system exactly"/>
  <arg name="safety_distance" default="0.5" doc="m the safety filter keeps between any two robot centres"/>
  <arg name="distributed" default="false" doc="one formation_agent per robot (its row of the config only) and the formation_coordinator, no central formation node"/>
  <arg name="jitter" default="0.0" doc="distributed: each agent period is 1/rate times U(1 - jitter, 1 + jitter)"/>
  <arg name="robots" default="true" doc="false: no robot-side nodes (each robot runs robot.launch itself, distributed)"/>
  <arg name="one_process" default="false" doc="every agent pose_conv and first_turn_then_move in one process (robot_nodes)"/>
  <arg name="robot_processes" default="1" doc="one_process:=true: the agents' robot-side nodes in this many processes (robot_nodes, robot_nodes_2, ...; the agents split in order into groups as equal as can be), for a large team on several cores"/>
  <arg name="rviz" default="false" doc="rviz with rviz/formation.rviz and the formation_markers node"/>
  <arg name="localization" default="" doc="sim:=none, a lab: each robot's localization, a geometry_msgs/PoseStamped topic with {agent} for the robot's name (motion capture: /vrpn_client_node/{agent}/pose), relayed to robot_pose in place of pose_conv; empty: pose_conv turns the turtlesim-like pose into robot_pose"/>
  <arg name="base_cmd_vel" default="cmd_vel" doc="each robot's base velocity topic, relative to its namespace (a TurtleBot 2: mobile_base/commands/velocity): the last layer's output"/>
  <arg name="base" default="ideal" doc="ideal: turtlesim's kinematics exactly; turtlebot2, turtlebot3: that base's caps, acceleration limits, command latency and timeout, and a motion capture's pose rate, latency and noise, in the headless simulator; the controllers' and safety filters' caps follow it"/>
  <arg name="publish_period" default="0.05" doc="headless: /clock and the poses once per this many simulated s (the control period; 0: every 16 ms step, as turtlesim)"/>
  <arg name="pipelined" default="true" doc="headless with one_process:=true: each tick's commands act a fixed 64 ms after the poses they answer, whenever they come (the simulator's ~pipelined): the same steps at every speed, and the simulator steps on while the robots compute; false: they act when they come"/>
  <arg name="lockstep_goals" default="true" doc="one_process:=true with the pipelined simulator: the formation node updates on the robot poses' stamps and every round of robot_nodes waits for the goals made from the poses of the round before (/team_goals): the same trajectories at every speed; false: the formation node on its timer, each controller taking its latest goal"/>
  <arg name="workspace" default="[0.0, 0.0, 11.088889, 11.088889]" doc="the arena [xmin, ymin, xmax, ymax], m, when the config sets no workspace (default: the simulator's world)"/>
  <arg name="pace" default="0.05" doc="headless: never step more than this many simulated s past a driven turtle's last cmd_vel (lockstep with the drivers); 0: the world does not wait (machines.launch: robots on other hosts)"/>
  <arg name="pose_source" default="auto" doc="one_process:=true: what feeds the hosted pose_convs: pose (each turtle's own pose topic, as a separate pose_conv), team_poses (the headless simulator's one /team_poses a control period, which robot_nodes reads for its safety filters anyway: no message per turtle), auto (team_poses with sim:=headless and no localization, else pose)"/>
  <arg name="exit_when_done" default="true" doc="the launch ends after the scenario summary"/>
  <include file="$(find formation_bringup)/launch/series.launch" pass_all_args="true">
    <arg name="series" value="3"/>
  </include>
</launch>
