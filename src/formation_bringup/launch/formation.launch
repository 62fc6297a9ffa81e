<launch>
  <!-- The whole system of the report: simulator, one pose_conv and first_turn_then_move per
       agent of the config, and the formation_stabilization node. square.launch, line.launch and
       series.launch (launch/series{1,2,3}.launch) include it; see the README for the args. -->
  <arg name="formation" default="square"/>   <!-- active formation of the default config -->
  <arg name="default_config" value="$(find formation_bringup)/config/default.yaml"/>
  <arg name="config" default="$(find formation_bringup)/config/default.yaml" doc="formation config (YAML of the formation node parameters); its own formation is then the active one"/>   <!-- = default_config -->
  <arg name="seed" default="0" doc="random seed of the spawn positions"/>
  <arg name="real_time_factor" default="1.0" doc="simulated time speed of the headless simulator (0: as fast as it can)"/>
  <arg name="record" default="false" doc="record every agent pose, robot_pose, goal, cmd_vel, the shape error and the scenario events"/>
  <arg name="bag" default="$(env HOME)/.ros/$(arg formation).bag" doc="where record writes"/>
  <arg name="sim" default="headless" doc="headless (owns /clock), turtlesim (the real one, where installed; wall time) or none (no simulator, no spawner: the robots' own localization on each pose and their bases on each cmd_vel; wall time)"/>      <!-- headless | turtlesim | none -->
  <arg name="snapshot_path" default="$(env HOME)/.ros/$(arg formation).png" doc="where the simulator snapshot service writes its PNG"/>
  <arg name="respawn" default="false" doc="roslaunch respawns the nodes that die, but not spawn_agents and the agents launcher (required) nor the recorder"/>
  <arg name="lossy" default="false" doc="put a lossy_relay in every agent robot_pose (drop and delay)"/>        <!-- drop and delay robot poses (lossy_relay) -->
  <arg name="drop" default="0.2" doc="lossy: share of robot poses lost"/>
  <arg name="max_delay" default="0.3" doc="lossy: largest delay of a robot pose, s"/>
  <arg name="safety" default="robot" doc="robot: a safety filter per robot beside its controller (true: the same); central: one filter for all; false: none, the report's system exactly"/>
  <arg name="safety_mode" value="$(eval 'robot' if str(arg('safety')).lower() in ('true', '1', 'robot') else ('false' if str(arg('safety')).lower() in ('false', '0') else str(arg('safety'))))"/>
  <arg name="robot_safety" value="$(eval str(arg('safety')).lower() in ('true', '1', 'robot'))"/>
  <arg name="central_safety" value="$(eval str(arg('safety')).lower() == 'central')"/>
  <arg name="any_safety" value="$(eval str(arg('safety')).lower() not in ('false', '0'))"/>   <!-- robot | central | false (launch_agents refuses any other) -->
  <arg name="safety_distance" default="0.5" doc="m the safety filter keeps between any two robot centres"/>   <!-- m between centres (formation_safety.safety.DEFAULTS) -->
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
  <arg name="pose_source_mode" value="$(eval arg('pose_source') if arg('pose_source') != 'auto' else ('team_poses' if arg('one_process') and arg('sim') == 'headless' and arg('localization') == '' else 'pose'))"/>
  <!-- robot_nodes fed from team_poses (and no lossy_relay, no localization) also publishes every
       robot_pose of a period in one /robot_poses: the formation node and the emergency stop read
       that. Decided here only: launch_agents passes it on to robot_nodes.launch -->
  <arg name="robot_poses" value="$(eval '/robot_poses' if arg('robots') and arg('one_process') and arg('pose_source_mode') == 'team_poses' and not arg('lossy') and arg('localization') == '' else '')"/>
  <!-- robot_nodes driving the headless simulator's turtles (no central filter between them, no
       base topic of a lab's own): the commands of each tick in one /team_cmd_vel, which the
       simulator reads instead of each robot's cmd_vel (still published to everyone else).
       Decided here only: launch_agents passes it on to robot_nodes.launch -->
  <arg name="team_cmd_vel" value="$(eval '/team_cmd_vel' if arg('robots') and arg('one_process') and arg('sim') == 'headless' and not arg('central_safety') and arg('base_cmd_vel') == 'cmd_vel' else '')"/>

  <!-- the goals' lockstep, with the pipelined simulator and one robot_nodes fed from team_poses:
       the formation node updates on the /robot_poses stamps and answers each one on /team_goals,
       and robot_nodes' every round waits for the answer to the robot_poses before it, so that
       the goals a round takes do not depend on when they came (formation_bringup.goal_lock).
       Decided here only: launch_agents passes it on to robot_nodes.launch -->
  <arg name="team_goals" value="$(eval '/team_goals' if arg('lockstep_goals') and arg('robot_poses') != '' and arg('team_cmd_vel') != '' and arg('pipelined') and float(arg('pace')) > 0 and int(arg('robot_processes')) == 1 and not arg('distributed') else '')"/>

  <!-- The headless simulator owns the clock; the real turtlesim knows only wall time. -->
  <param name="/use_sim_time" value="$(eval arg('sim') == 'headless')"/>

  <!-- Without respawn, a simulator or formation node that dies (a refused configuration, say)
       stops the whole launch, with its message, instead of leaving robots waiting. -->
  <arg name="required" value="$(eval not arg('respawn'))"/>
  <node if="$(eval arg('sim') == 'headless')" pkg="headless_turtlesim" type="turtlesim_node"
        name="turtlesim" output="screen" respawn="$(arg respawn)" required="$(arg required)">
    <param name="real_time_factor" value="$(arg real_time_factor)"/>
    <param name="snapshot_path" value="$(arg snapshot_path)"/>
    <!-- keep pace with the drivers: no step more than one control period (the controllers' and
         the safety filter's 20 Hz) past any driven turtle's last cmd_vel -->
    <param name="pace" value="$(arg pace)"/>
    <!-- /clock and the poses once per control period, not every 16 ms step: every driver's
         period is a multiple of 50 ms, so each still ticks at the step it would with /clock
         every step, for a third of the messages (doc/pacing.md) -->
    <param name="publish_period" value="$(arg publish_period)"/>
    <!-- ... and wait up to 5 wall s for a driver's next command before it is left behind (a
         paused controller): the node's 1 s left a loaded machine's slow robot_nodes behind, and
         the robots drove on unfiltered in simulated time (distributed swap8: 0.43 m) -->
    <param name="pace_timeout" value="5.0"/>
    <!-- ... and no faster than real time while a turtle has had no cmd_vel yet (the team being
         spawned): nothing paces the simulator for it, and running free there (80x and more at
         100 turtles) took the start-up's CPU: four turtles start in 5.3-5.4 s against 6.4-7.0 s (doc/pacing.md) -->
    <param name="undriven_real_time_factor" value="1.0"/>
    <!-- safety:=robot: every robot's pose in one message, for the per-robot filters' neighbours
         (and, pose_source team_poses, for every robot's pose_conv in robot_nodes) -->
    <param name="team_poses_rate" value="$(eval 20.0 if arg('robot_safety') or arg('pose_source_mode') == 'team_poses' else 0.0)"/>
    <param name="team_cmd_vel" value="$(arg team_cmd_vel)"/>   <!-- '': only each turtle's cmd_vel -->
    <!-- ... each batch acting a fixed number of steps after the tick of its stamp (lockstep with the
         robots' rounds overlapped with the simulator's steps) -->
    <param name="pipelined" value="$(eval arg('pipelined') and arg('team_cmd_vel') != '' and float(arg('pace')) > 0)"/>
    <!-- the robots' bases and localization (headless_turtlesim.bases); the pose noise seeded as the spawn -->
    <param name="base" value="$(arg base)"/>
    <param if="$(eval arg('base') != 'ideal')" name="noise_seed" value="$(arg seed)"/>
  </node>
  <node if="$(eval arg('sim') == 'turtlesim')" pkg="turtlesim" type="turtlesim_node" name="turtlesim"
        output="screen" respawn="$(arg respawn)" required="$(arg required)"/>

  <node unless="$(arg distributed)" pkg="formation_stabilization" type="formation_stabilization_node"
        name="formation_stabilization" output="screen" respawn="$(arg respawn)" required="$(arg required)">
    <!-- the arena: the config's workspace, else the workspace arg -->
    <rosparam subst_value="true">workspace: $(arg workspace)</rosparam>
    <param name="robot_poses" value="$(arg robot_poses)"/>   <!-- '': one robot_pose subscription per agent -->
    <param name="team_goals" value="$(arg team_goals)"/>   <!-- '': no lockstep, a timer's updates -->
    <rosparam command="load" file="$(arg config)"/>
    <param if="$(eval arg('config') == arg('default_config'))" name="formation" value="$(arg formation)"/>
    <!-- with a filter: formations with slots closer than safety_distance are refused, under twice it warned of -->
    <param if="$(arg any_safety)" name="safety_distance" value="$(arg safety_distance)"/>
  </node>
  <!-- distributed:=true: no central formation node. The coordinator, under the same name, owns
       set_formation / set_rotation and the status, and publishes the active formation that every
       agent's formation_agent (agent.launch) follows; the goals come only from the agents. -->
  <node if="$(arg distributed)" pkg="formation_stabilization" type="formation_coordinator"
        name="formation_stabilization" output="screen" respawn="$(arg respawn)" required="$(arg required)">
    <rosparam subst_value="true">workspace: $(arg workspace)</rosparam>
    <param name="robot_poses" value="$(arg robot_poses)"/>   <!-- '': one robot_pose subscription per agent -->
    <rosparam command="load" file="$(arg config)"/>
    <param if="$(eval arg('config') == arg('default_config'))" name="formation" value="$(arg formation)"/>
    <!-- with a filter: formations with slots closer than safety_distance are refused, under twice it warned of -->
    <param if="$(arg any_safety)" name="safety_distance" value="$(arg safety_distance)"/>
  </node>

  <!-- safety:=central: the controllers publish cmd_vel_wanted (agent.launch); this node keeps every
       pair safety_distance apart and clear of the walls, and publishes cmd_vel. (safety:=robot:
       each robot's own filter, agent.launch.) -->
  <node if="$(arg central_safety)" pkg="formation_safety" type="safety_filter" name="safety_filter"
        output="screen" respawn="$(arg respawn)" required="$(arg required)">
    <!-- the agents and the arena come from the formation node's ~status -->
    <param name="safety_distance" value="$(arg safety_distance)"/>
    <rosparam if="$(eval arg('base') != 'ideal')" command="load" file="$(find formation_bringup)/config/base/$(arg base).yaml"/>   <!-- the base's caps -->
  </node>

  <!-- the emergency stop, in every mode: /set_emergency_stop true holds every robot at its last
       layer before the base (its filter, the central filter, or its controller), until false;
       it also stops them all when a robot's robot_pose is silent for over pose_timeout s -->
  <node pkg="formation_safety" type="emergency_stop" name="emergency_stop" output="screen"
        respawn="$(arg respawn)" required="$(arg required)">
    <param name="pose_timeout" value="1.0"/>
    <param name="robot_poses" value="$(arg robot_poses)"/>
  </node>

  <!-- safety:=robot with a simulator that has no team_poses of its own (sim:=turtlesim): every
       robot_pose gathered into one message -->
  <node if="$(eval arg('robot_safety') and arg('sim') != 'headless')" pkg="formation_safety"
        type="team_poses" name="team_poses" output="screen" respawn="$(arg respawn)"/>

  <!-- the agents come from the formation node's ~status -->
  <node unless="$(eval arg('sim') == 'none')" pkg="formation_testbed" type="spawn_agents" name="spawn_agents" output="screen" required="true">
    <param name="seed" value="$(arg seed)"/>
    <!-- restarts to watch for only when roslaunch respawns: otherwise a simulator that dies ends
         the launch, and watching costs every agent's robot_pose at full rate -->
    <param name="watch" value="$(arg respawn)"/>
  </node>

  <!-- One agent.launch per agent of the config (roslaunch XML cannot loop). -->
  <node if="$(arg robots)" pkg="formation_bringup" type="launch_agents" name="agents" required="true" output="screen"
        args="--sim $(arg sim) $(arg config) respawn:=$(arg respawn) lossy:=$(arg lossy) drop:=$(arg drop) max_delay:=$(arg max_delay) seed:=$(arg seed) safety:=$(arg safety_mode) safety_distance:=$(arg safety_distance) distributed:=$(arg distributed) jitter:=$(arg jitter) one_process:=$(arg one_process) robot_processes:=$(arg robot_processes) pose_source:=$(arg pose_source_mode) robot_poses:='$(arg robot_poses)' team_cmd_vel:='$(arg team_cmd_vel)' team_goals:='$(arg team_goals)' base:=$(arg base) localization:='$(arg localization)' base_cmd_vel:=$(arg base_cmd_vel) workspace:='$(arg workspace)'"/>

  <!-- rviz:=true: the formation's markers (walls, slots, goals, graph, safety circles) and rviz -->
  <node if="$(arg rviz)" pkg="formation_stabilization" type="formation_markers" name="formation_markers"
        output="screen" respawn="$(arg respawn)">
    <!-- the config and state are the formation node's (its parameters and ~status) -->
    <param if="$(arg any_safety)" name="safety_distance" value="$(arg safety_distance)"/>  <!-- circles -->
  </node>
  <node if="$(arg rviz)" pkg="rviz" type="rviz" name="rviz" respawn="$(arg respawn)"
        args="-d $(find formation_bringup)/rviz/formation.rviz"/>

  <node if="$(arg record)" pkg="rosbag" type="record" name="recorder" output="screen"
        args="--lz4 -O $(arg bag) -e '/[^/]+/(pose|robot_pose|goal|cmd_vel|cmd_vel_wanted)|/formation_stabilization/shape_error|/safety_filter/closest_approach|/[^/]+/safety_filter/closest|/scenario/events'"/>
</launch>
