"""The robot_nodes node: every agent's pose_conv and first_turn_then_move in one process.

What a nodelet manager does for roscpp: one process (one ROS node, ``/robot_nodes``) hosts, for
each agent of ``~agents``, a ``pose_conv.node.PoseConv`` and a
``first_turn_then_move.node.FirstTurnThenMoveNode`` (the classes of the separate nodes), each
with the names the separate node would have in the agent's namespace
(formation_bringup.robot_scope):

    sub  /<agent>/pose        turtlesim/Pose               (pose_conv)
    pub  /<agent>/robot_pose  geometry_msgs/PoseStamped    (pose_conv)
    pub  /tf                                                (pose_conv, when publish_tf)
    sub  /<agent>/robot_pose, /<agent>/goal  PoseStamped    (first_turn_then_move)
    pub  /<agent>/cmd_vel     geometry_msgs/Twist           (first_turn_then_move)
    srv  /<agent>/first_turn_then_move/set_enabled  std_srvs/SetBool

and with ``~safety`` 'robot' its own safety filter, a
``formation_safety.robot_filter_node.RobotFilterNode`` with the separate robot_safety_filter's
names (``/<agent>/safety_filter``): the controller hands it every command in-process (no
message hop between the two; cmd_vel_wanted is still published), pose_conv its robot pose:

    sub  /team_poses          formation_msgs/TeamPoses     (the neighbours)
    pub  /<agent>/cmd_vel     geometry_msgs/Twist          (the filtered command)
    pub  /<agent>/safety_filter/closest, /<agent>/safety_filter/blocked

Each agent's parameters are read where the separate nodes read theirs:
``/<agent>/pose_conv/{frame_id,child_frame_id,publish_tf}`` and
``/<agent>/first_turn_then_move/{rate,timeout,frame_id,max_linear,...,workspace}`` and
``/<agent>/safety_filter/{workspace,safety_distance,...}`` (see those nodes). A bad one is
fatal: logfatal naming it (the full name), exit 1.

Private parameters:
    ~agents                      list of agent names (required; the launch passes the config's)
    ~pose_conv_remap             {name: new name} applied to every pose_conv's topics, as a
                                 <remap> in agent.launch ({robot_pose: robot_pose_sent} for lossy:=true)
    ~first_turn_then_move_remap  the same for the controllers ({cmd_vel: cmd_vel_wanted} for safety:=true)
    ~safety                      'robot': host every agent's own safety filter too (the
                                 controllers' remap is then {cmd_vel: cmd_vel_wanted}); anything
                                 else: none (default 'false'; 'central' is one node elsewhere)
    ~tick                        'shared' (default: one loop ticks every controller of a rate) or
                                 'per_agent' (one loop per controller, as separate nodes have)
    ~pose_conv                   bool (true): host every agent's pose_conv; false: the
                                 localization publishes robot_pose itself (agent.launch's
                                 localization relay, localization:=TOPIC)
    ~base_cmd_vel                str ('cmd_vel'): the base's velocity topic, relative to each
                                 agent's namespace (a TurtleBot 2's mobile_base/commands/velocity):
                                 what the agent's own filter publishes (without a filter, the
                                 controllers' remap says it)
    ~intra_process               bool (true): each pose_conv hands its robot pose to its agent's
                                 controller directly, in this process (as nodelets in one manager
                                 pass messages: no serialisation, no loopback connection, no
                                 backlog behind the other agents' messages); robot_pose is still
                                 published for every other node. Only where the controller's
                                 robot_pose is pose_conv's (not with lossy:=true, where the
                                 lossy_relay sits between them). false: the controller subscribes
                                 robot_pose like the separate node.
    ~pose_source                 'pose' (default: each hosted pose_conv subscribes its turtle's
                                 /<agent>/pose, as the separate node does) or 'team_poses':
                                 every hosted pose_conv is fed from the one /team_poses
                                 (formation_msgs/TeamPoses) the process reads anyway for its
                                 safety filters, so no /<agent>/pose subscription and no
                                 delivery per agent (the simulator then publishes no /pose
                                 nobody reads). A robot's pose is converted only when its stamp
                                 in team_poses is newer than the last one converted (a stream
                                 that gave no new pose gives no new robot_pose); robot_pose is
                                 stamped on arrival, as pose_conv stamps a Pose (with
                                 ~team_goals, with its stamp in team_poses). Needs a
                                 team_poses publisher (the simulator's ~team_poses_rate).
                                 Under simulated time with one tick loop (~tick shared, one
                                 rate), the controllers then tick on the team_poses that
                                 completes each period, after its /clock and its poses, in the
                                 thread that read it, instead of on a timer woken by /clock
                                 (formation_common.tick.EventTicks): no faster than team_poses come.
    ~robot_poses                 str ('': none): with ~pose_source team_poses, also publish the
                                 robot_poses converted from each team_poses in one
                                 formation_msgs/TeamPoses on this topic (formation.launch: /robot_poses),
                                 where the formation node and the emergency stop read them (their
                                 ~robot_poses): two deliveries a control period instead of two per
                                 robot. Each robot's <agent>/robot_pose is published as before (to
                                 whoever subscribes it). Every agent's pose_conv frame_id must agree.
    ~team_cmd_vel                str ('': none): send the commands each tick loop gives its robots'
                                 bases in one formation_msgs/TeamCommands on this topic
                                 (formation.launch: /team_cmd_vel, which the headless simulator
                                 reads: one delivery a period instead of one per robot;
                                 formation_bringup.command_batch). Each robot's cmd_vel is still
                                 published to every other subscriber. Only for robots whose last
                                 layer publishes /<agent>/cmd_vel (the simulator's turtle topic).
    ~team_cmd_vel_reader         str ('/turtlesim'): the node that reads ~team_cmd_vel, to which
                                 each robot's own cmd_vel is then not sent
    ~team_goals                  str ('': none): the goals' lockstep (formation_bringup.goal_lock):
                                 the formation node answers each ~robot_poses on this topic
                                 (formation_msgs/TeamPoses, its ~team_goals) with the goals it made
                                 from it; each round waits for the answer to the robot_poses before
                                 it and hands those goals to the controllers (which still take
                                 any other node's goal from their goal topics, as ever). Needs ~robot_poses and the event ticks (simulated
                                 time, one tick loop, ~pose_source team_poses). There the robot
                                 poses are stamped with the team_poses' own stamps and the safety
                                 filters read the round's stamp as the time, so that nothing a round
                                 computes depends on when its messages came (formation.launch sets
                                 it with one_process:=true and the pipelined simulator).
"""
import sys
import threading

import rospy
import tf2_ros
from formation_msgs.msg import TeamPoses
from geometry_msgs.msg import Pose2D

from formation_common.tick import EventTicks, loop_publisher, run_ticks, wait_for_time
from formation_bringup.command_batch import CommandBatch
from formation_bringup.goal_lock import GoalLock
from first_turn_then_move.control import FirstTurnThenMove
from first_turn_then_move.node import FirstTurnThenMoveNode
from first_turn_then_move.params import check_params as controller_params
from formation_common import params as checks
from formation_common.geometry import quaternion_yaw
from formation_common.throttle import every
from formation_bringup import robot_scope
from formation_safety import robot_filter_node
from pose_conv.node import PoseConv
from pose_conv.params import check_params as pose_conv_params

LOG_PERIOD = 5.0
CLOCK_WAIT = 1.0      # wall s a team_poses waits for the /clock of its stamp (event ticks)
PC, FTM, SF = 'pose_conv', 'first_turn_then_move', 'safety_filter'


def fatal(problems):
    for p in problems:
        rospy.logfatal('robot_nodes: ' + p)
    sys.exit(1)


class TeamPoseFeed:
    """Feeds the hosted pose_convs (``convs``: {name: PoseConv}) from /team_poses: one
    subscription for all of them instead of one /<agent>/pose each (``~pose_source``
    team_poses). Each robot's pose is converted once per new stamp. ``topic`` None: no
    subscription (the caller calls ``on_team``)."""

    def __init__(self, convs, topic='/team_poses', batch=None, ticks=None, lock=None):
        self.convs = convs
        # the goals' lockstep (~team_goals): robot poses stamped as team_poses stamps them, and
        # each robot_poses batch noted for the answer the next round waits for
        self.lock = lock
        # a formation_common.tick.EventTicks (simulated time, one tick loop): each message's
        # poses, then the round of ticks its stamp completes, in this thread
        self.ticks = ticks
        self.late = False     # a /clock not come within CLOCK_WAIT (warned once)
        self.last = {}        # name -> stamp (s) of its latest pose converted
        # a TeamPoses publisher (~robot_poses): every robot_pose converted from one message, in one
        self.batch = batch
        # queue 1, as the filters' TeamCache on the same topic (rospy shares one queue): each
        # message has every robot's latest pose, so a newer one waiting makes an older one moot
        self.sub = rospy.Subscriber(topic, TeamPoses, self.on_team, queue_size=1) if topic else None

    def on_team(self, msg):
        if not len(msg.names) == len(msg.poses) == len(msg.stamps):
            every(LOG_PERIOD, ('robot_nodes', 'team_poses', id(self)), rospy.logwarn,
                  'robot_nodes: ignoring a team_poses with %d names, %d poses and %d stamps'
                  % (len(msg.names), len(msg.poses), len(msg.stamps)))
            return
        if self.ticks is not None and not wait_for_time(msg.header.stamp, CLOCK_WAIT) and not self.late:
            # the simulator writes a step's /clock before its team_poses: the time comes at once,
            # read by another thread, unless no /clock comes at all (a team_poses from elsewhere)
            self.late = True
            rospy.logwarn('robot_nodes: a team_poses stamped %.3f s came %g wall s before the /clock of '
                          'its time; ticking on it anyway' % (msg.header.stamp.to_sec(), CLOCK_WAIT))
        done = []
        for name, p, t in zip(msg.names, msg.poses, msg.stamps):
            conv = self.convs.get(name)
            if conv is None:
                continue
            stamp = t.to_sec()
            last = self.last.get(name)
            if last is not None and stamp <= last and last - stamp < 1.0:
                continue      # no new pose of this robot (a time going back more than 1 s: a restart)
            self.last[name] = stamp
            out = conv.convert(p.x, p.y, p.theta, t if self.lock is not None else None)
            if out is not None:
                done.append((name, out))
        if self.ticks is not None:
            # the commands first: the simulator, which waits for them, steps on while the
            # robot poses go to the formation node and the emergency stop
            self.ticks.on_message(msg.header.stamp)
        if self.batch is not None and done:
            self.batch.publish(robot_poses(done, msg.header.stamp if self.lock is not None else None))
            if self.lock is not None:
                self.lock.published(msg.header.stamp, self.batch)
        if self.ticks is not None:
            if self.ticks.take_slower():
                every(LOG_PERIOD * 12, ('robot_nodes', 'slow team_poses', id(self)), rospy.logwarn,
                      'robot_nodes: the controllers tick on each /team_poses (one tick loop, simulated '
                      'time), and team_poses came more than 1.5 periods apart three times in a row: ticks '
                      'no faster than team_poses (the simulator\'s ~team_poses_rate below the controllers\' '
                      'rate?)')


def robot_poses(done, stamp=None):
    """One formation_msgs/TeamPoses of robot_pose messages ``done`` [(name, PoseStamped)], all in
    one frame: what ~robot_poses publishes for the formation node and the emergency stop, one
    message a control period instead of one per robot; stamped ``stamp`` (default: the first
    robot_pose's stamp)."""
    msg = TeamPoses()
    msg.header.stamp = done[0][1].header.stamp if stamp is None else stamp
    msg.header.frame_id = done[0][1].header.frame_id
    for name, out in done:
        p, o = out.pose.position, out.pose.orientation
        msg.names.append(name)
        msg.poses.append(Pose2D(p.x, p.y, quaternion_yaw(o.x, o.y, o.z, o.w)))   # finite: convert checked it
        msg.stamps.append(out.header.stamp)
    return msg


def _getter(prefix):
    return lambda name, default: rospy.get_param(prefix + name, default)


def read_config():
    """The node's own and every agent's parameters, all checked; fatal on any problem."""
    agents = rospy.get_param('~agents', None)
    problems = ['bad parameter ~agents: ' + p for p in robot_scope.check_agents(agents)]
    remaps = {}
    for node in (PC, FTM):
        remaps[node] = rospy.get_param('~%s_remap' % node, None)
        problems += ['bad parameter ~%s_remap: %s' % (node, p)
                     for p in robot_scope.check_remap(node, remaps[node])]
    tick = rospy.get_param('~tick', 'shared')
    if tick not in robot_scope.TICKS:
        problems.append('bad parameter ~tick: must be one of %s, got %r' % (', '.join(robot_scope.TICKS), tick))
    intra = rospy.get_param('~intra_process', True)
    if checks.boolean(intra):
        problems.append('bad parameter ~intra_process: ' + checks.boolean(intra))
    safety = str(rospy.get_param('~safety', False))   # the launch files' 'false' is read as a bool
    host_pc = rospy.get_param('~pose_conv', True)
    if checks.boolean(host_pc):
        problems.append('bad parameter ~pose_conv: ' + checks.boolean(host_pc))
    pose_source = rospy.get_param('~pose_source', 'pose')
    if pose_source not in robot_scope.POSE_SOURCES:
        problems.append('bad parameter ~pose_source: must be one of %s, got %r' % (', '.join(robot_scope.POSE_SOURCES), pose_source))
    batch = rospy.get_param('~robot_poses', '')
    if checks.optional_topic(batch):
        problems.append('bad parameter ~robot_poses: ' + checks.optional_topic(batch))
    elif batch and (pose_source != 'team_poses' or not host_pc):
        problems.append('bad parameter ~robot_poses: %s needs the pose_convs hosted here and fed from team_poses '
                        '(~pose_source team_poses, ~pose_conv true)' % batch)
    team_cmd = rospy.get_param('~team_cmd_vel', '')
    if checks.optional_topic(team_cmd):
        problems.append('bad parameter ~team_cmd_vel: ' + checks.optional_topic(team_cmd))
    reader = rospy.get_param('~team_cmd_vel_reader', '/turtlesim')
    if checks.node_name(reader):
        problems.append('bad parameter ~team_cmd_vel_reader: ' + checks.node_name(reader))
    base_cmd_vel = rospy.get_param('~base_cmd_vel', 'cmd_vel')
    if checks.topic(base_cmd_vel):
        problems.append('bad parameter ~base_cmd_vel: ' + checks.topic(base_cmd_vel))
    goals = rospy.get_param('~team_goals', '')
    if checks.optional_topic(goals):
        problems.append('bad parameter ~team_goals: ' + checks.optional_topic(goals))
    elif goals and not batch:
        problems.append('bad parameter ~team_goals: %s answers each ~robot_poses: needs ~robot_poses set' % goals)
    if problems:
        fatal(problems)
    per_agent, warnings = {}, []
    for agent in agents:
        ns = robot_scope.agent_namespace(agent)
        prefix = robot_scope.private_prefix(agent, PC)
        pc, pc_problems = pose_conv_params(_getter(prefix), ns, prefix)
        prefix = robot_scope.private_prefix(agent, FTM)
        ftm, ftm_problems, ftm_warnings = controller_params(_getter(prefix), prefix)
        problems += pc_problems + ['bad parameter %s: %s' % (n, r) for n, r in ftm_problems]
        warnings += ftm_warnings
        filt = None
        if safety == 'robot':
            prefix = robot_scope.private_prefix(agent, SF)
            filt, sf_opts, sf_problems = robot_filter_node.read_params(_getter(prefix), prefix)
            problems += ['bad parameter %s: %s' % (n, r) for n, r in sf_problems]
            filt = filt and (filt, sf_opts)
        per_agent[agent] = (pc, ftm, filt)
    frames = sorted({pc[0] for pc, _, _ in per_agent.values() if pc})
    if batch and len(frames) > 1:
        problems.append('bad parameter ~robot_poses: one message holds one frame, but the agents\' pose_conv '
                        'frame_id are %s' % ', '.join(frames))
    if problems:
        fatal(problems)
    for text in warnings:
        rospy.logwarn('robot_nodes: ' + text)
    # what feeds the hosted pose_convs: 'pose', 'team_poses', or None (none hosted)
    pc_source = pose_source if host_pc else None
    return agents, remaps, tick, intra, per_agent, pc_source, base_cmd_vel, batch, (team_cmd, reader), goals


def _robot_filter(agent, filt, opts, pose_topic, local_pose, teams, cmd_vel='cmd_vel'):
    """The agent's own safety filter with the separate node's names; None without one. ``teams``
    {frame: TeamCache}: one /team_poses subscription for every filter of the process."""
    if filt is None:
        return None
    if opts['frame_id'] not in teams:
        teams[opts['frame_id']] = robot_filter_node.TeamCache('/team_poses', opts['frame_id'], 'robot_nodes')
    ns = robot_scope.agent_namespace(agent)
    return robot_filter_node.RobotFilterNode(
        agent, filt, opts['frame_id'], opts['blocked_after'],
        topics=dict(robot_pose=pose_topic, team_poses='/team_poses',
                    cmd_vel=cmd_vel if cmd_vel.startswith('/') else ns + cmd_vel),
        private=robot_scope.private_prefix(agent, SF), label='%s/%s' % (agent, SF), local_wanted=True,
        local_pose=local_pose, team=teams[opts['frame_id']])


def main():
    """Hosts every agent's robot-side nodes until shutdown."""
    rospy.init_node('robot_nodes')
    agents, remaps, tick, intra, per_agent, pc_source, base_cmd_vel, batch, (team_cmd, reader), team_goals = \
        read_config()
    commands = CommandBatch(team_cmd, reader) if team_cmd else None
    batched = []
    broadcaster = None
    controllers, rates, direct, filters, teams, convs = {}, {}, 0, 0, {}, {}
    guards = []
    # the goals' lockstep: the controllers' goals from the formation node's answers, per round
    lock = GoalLock(team_goals, controllers) if team_goals else None
    for agent in agents:
        (frame_id, child, publish_tf), (params, rate, timeout, ftm_frame, workspace), filt = per_agent[agent]
        if pc_source and publish_tf and broadcaster is None:
            broadcaster = tf2_ros.TransformBroadcaster()   # one /tf publisher for all
        pc_topics = robot_scope.topic_names(agent, PC, remaps[PC])
        topics = robot_scope.topic_names(agent, FTM, remaps[FTM])
        local = bool(pc_source) and intra and topics['robot_pose'] == pc_topics['robot_pose']
        guard = _robot_filter(agent, *(filt or (None, None)), pose_topic=topics['robot_pose'], local_pose=local,
                              teams=teams, cmd_vel=base_cmd_vel)
        node = FirstTurnThenMoveNode(FirstTurnThenMove(**params), ftm_frame, timeout, workspace,
                                     topics=topics,
                                     service=robot_scope.service_names(agent, FTM)['set_enabled'],
                                     label='%s/%s' % (agent, FTM), local_pose=local,
                                     on_command=guard.on_wanted if guard else None,
                                     ignore_goals_from=lock.answerers if lock else None)
        if guard is not None:
            guards.append(guard)
        if pc_source:
            convs[agent] = PoseConv(frame_id, child, publish_tf,
                                    pose_topic=pc_topics['pose'] if pc_source == 'pose' else None,
                                    robot_pose_topic=pc_topics['robot_pose'], broadcaster=broadcaster,
                                    label='%s/%s' % (agent, PC),
                                    local=([node.on_pose] + ([guard.on_pose] if guard else [])) if local else ())
        if commands is not None:
            # the last layer before the base: the robot's own filter, else its controller
            layer, attr = (guard, 'cmd_pub') if guard else (node, 'pub')
            if getattr(layer, attr).resolved_name == robot_scope.agent_namespace(agent) + 'cmd_vel':
                setattr(layer, attr, commands.publisher(agent, getattr(layer, attr)))
                batched.append(agent)
        filters += guard is not None
        direct += local
        # Client shutdown hooks run before rospy closes its connections: a last zero command each.
        rospy.on_shutdown(node.publish)
        controllers[agent], rates[agent] = node, rate
    groups = robot_scope.tick_groups(rates, tick)
    # Fed from /team_poses under simulated time with one tick loop, the controllers tick on the
    # team_poses that completes each period (formation_common.tick.EventTicks), in the thread
    # that read it: each round sees its step's poses, as no timer thread woken by /clock can
    # be sure to (doc/pacing.md, section 12).
    events = None
    if pc_source == 'team_poses' and len(groups) == 1 and not rospy.rostime.is_wallclock():
        rate, group = groups[0]
        events = EventTicks([controllers[a] for a in group], rate, commands,
                            prepare=lock.before_round if lock else None)
    if lock is not None:
        if events is None:
            fatal(['bad parameter ~team_goals: the goals\' lockstep needs the event ticks: simulated time, one '
                   'tick loop (~tick shared, one rate for every controller) and ~pose_source team_poses'])
        # the filters' time: the round's stamp plus one period, about when its command acts (the
        # pipelined simulator has it act 64 ms after the poses it answers), so that the poses'
        # age, by which each pair's barrier grows, is what it will be then, whatever the clock says
        act = 1.0 / groups[0][0]
        for guard in guards:
            guard.clock = lambda act=act: events.now() + act
    if pc_source == 'team_poses':
        TeamPoseFeed(convs, batch=loop_publisher(batch, TeamPoses) if batch else None,
                     ticks=events, lock=lock)   # its subscription keeps it
    hosted = ('a pose_conv (fed from /team_poses) and a first_turn_then_move each' if pc_source == 'team_poses' else
              'a pose_conv and a first_turn_then_move each' if pc_source else
              'a first_turn_then_move each (robot_pose from the localization)')
    if batch:
        hosted += ', every robot_pose also in one %s a period' % batch
    if base_cmd_vel != 'cmd_vel':
        hosted += ', the bases on %s' % base_cmd_vel
    if commands is not None:
        hosted += ', the commands of %d of them in one %s a tick for %s' % (len(batched), team_cmd, reader)
    if lock is not None:
        hosted += ', the goals of each round from the %s answer to the robot_poses before it' % team_goals
    rospy.loginfo('robot_nodes: %d agents (%s), %s; %d tick '
                  'loop%s (%s%s)%s%s%s%s' % (
                      len(agents), ', '.join(agents), hosted, len(groups), '' if len(groups) == 1 else 's',
                      ', '.join(sorted('%g Hz' % r for r in {r for r, _ in groups})),
                      ', on each /team_poses that completes a period' if events else '',
                      ', robot_pose handed over in-process for %d' % direct if direct else '',
                      ''.join(', %s remapped %s' % (n, remaps[n]) for n in (PC, FTM) if remaps[n]),
                      ', %d safety filters in-process' % filters if filters else '',
                      '' if broadcaster else ', no tf'))
    threads = [] if events else [
        threading.Thread(target=run_ticks, args=([controllers[a] for a in group], rate, commands),
                         name='tick-%s' % group[0], daemon=True) for rate, group in groups]
    for t in threads:
        t.start()
    rospy.spin()
