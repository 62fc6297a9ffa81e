"""The formation_stabilization node: every agent's robot_pose in, equation (1) goals out.

Private parameters (a YAML file loaded into the node, see config/default.yaml):
    ~agents            list of agent names, in the order of the matrices' rows (required)
    ~adjacency         n x n weights a_ij >= 0, a_ii = 0 (required)
    ~formations        map name -> n x 2 coordinates Z* (required)
    ~formation         name of the active formation (required)
    ~h                 relaxation rate, 0 < h < 1 (0.25)
    ~theta             formation rotation, radians, counter-clockwise (0.0)
    ~rate              goal updates per second, ROS time (10.0)
    ~reached_tolerance shape error (m) under which, held for 1 s, the formation is reached (0.1)
    ~stale_timeout     seconds without a pose after which an agent counts as silent (2.0), of
                       ROS time and of wall time both (formation_common.silence)
    ~frame_id          frame of robot_pose and goal (world)
    ~robot_poses       a formation_msgs/TeamPoses topic with every robot_pose ('': none, one
                       <agent>/robot_pose subscription each)
    ~workspace         [xmin, ymin, xmax, ymax] of the arena (none): a pose outside it is ignored
                       (a localization fault), a goal is clamped to 0.45 m inside it
                       (config.WALL_MARGIN)
    ~team_goals        a formation_msgs/TeamPoses topic ('': none, the default), with ~robot_poses:
                       the lockstep. The updates are then the ~robot_poses messages whose stamps
                       cross a multiple of 1/~rate (formation_common.tick.Crossings), each at
                       the time of its stamp, instead of a timer's; the first only at a crossing
                       of a multiple of START_PERIOD, with a subscriber of the answers since the
                       crossing before; and every robot_poses is answered on this
                       topic, stamped as it: with every goal of the update it made, or with no
                       names (none). robot_nodes' ~team_goals waits for the answer before its
                       next round, so that the goals a round takes do not depend on when they
                       came (formation.launch sets both with one_process:=true and the pipelined
                       simulator). Each <agent>/goal then goes to every subscriber but the
                       answers' (robot_nodes has the goals in the answer). A timer still ticks
                       while no robot_poses has come for
                       FALLBACK_PERIODS periods and FALLBACK_WALL s.

Per agent (names relative to the node's namespace): subscribes <agent>/robot_pose
(geometry_msgs/PoseStamped), publishes <agent>/goal (geometry_msgs/PoseStamped). With
~robot_poses (a topic, '' by default) it subscribes that one formation_msgs/TeamPoses instead
(every robot_pose of a control period in one message: robot_nodes' ~robot_poses, which
formation.launch sets with one_process:=true fed from /team_poses), the same checks per robot.
Publishes ~shape_error (std_msgs/Float64) at every update and ~status
(formation_msgs/FormationStatus, latched): at once when something changes (a formation
or rotation asked for, the first update with every pose, the formation reached or left, agents
going silent or coming back), otherwise once a second of ROS time. Services ~set_formation,
~set_rotation, and ~set_paused (std_srvs/SetBool: true holds every robot where it is, its goal
its position when the pause came, until false; formation_stabilization.pause), with the latched
~paused (std_msgs/Bool). The parameters are the node's input only: it sets none at run time.
"""
import threading
import time

import numpy as np
import rospy
from geometry_msgs.msg import PoseStamped
from std_msgs.msg import Float64
from formation_common import silence
from formation_common.tick import Crossings, loop_publisher, publish_except
from geometry_msgs.msg import Pose2D
from formation_common.throttle import every

from formation_msgs.msg import FormationStatus, TeamPoses

from formation_stabilization import algorithm, config, node_common
from formation_stabilization.pause import Hold

DIM = 2  # the node works in the plane; a pose's z is ignored
HOLD = 1.0          # s under reached_tolerance for the formation to count as reached
STATUS_PERIOD = 1.0  # s of ROS time between status messages when nothing changes
PROGRESS_HELD = 10.0  # s of ROS time between progress lines once the formation is reached (1 s before)
# lockstep (~team_goals): the first update comes at a robot_poses stamp crossing a multiple of this
# (s): the simulator's 16 ms steps, the controllers' 20 Hz rounds and the 10 Hz updates fall the
# same way every 0.4 s, so a formation started at any such crossing runs through the same steps
START_PERIOD = 0.4
# lockstep: the timer ticks in place of the robot_poses while none has come for this many periods
# of ROS time and this many s of wall time
FALLBACK_PERIODS = 5.0
FALLBACK_WALL = 1.0


class FormationNode:
    """Holds the latest pose of every agent and publishes the goals of equation (1)."""

    def __init__(self, cfg):
        self.cfg = cfg
        self.lock = threading.Lock()
        n = cfg.n
        self.positions = np.zeros((n, DIM))
        # ROS time (s) of each agent's latest pose, by index, and the wall time it came
        self.latest = silence.Latest(cfg.stale_timeout)
        # CSR for a large sparse graph, a dense array otherwise (algorithm.use_sparse's rule):
        # every step then costs O(edges), and a 10,000-agent ring needs 0.5 MB, not 800 MB.
        self.a = algorithm.preferred(cfg.adjacency)
        self._select(cfg.formation, cfg.formations[cfg.formation], cfg.theta)
        self.goal_pubs = [loop_publisher('%s/goal' % name, PoseStamped) for name in cfg.agents]
        self.error_pub = rospy.Publisher('~shape_error', Float64, queue_size=1)
        self.status_pub = rospy.Publisher('~status', FormationStatus, queue_size=5, latch=True)
        self.change = 0                   # formation and rotation changes so far
        self.error = float('nan')
        self.waiting = list(cfg.agents)
        self.silent = []
        self.last_status = None           # ROS time of the last status message
        # lockstep (~team_goals): updates on the robot_poses stamps, each message answered
        self.answers = loop_publisher(cfg.team_goals, TeamPoses) if cfg.team_goals else None
        self.crossings = Crossings(round(1e9 / cfg.rate)) if cfg.team_goals else None
        self.start_crossings = Crossings(round(1e9 * START_PERIOD)) if cfg.team_goals else None
        self.updated = False              # lockstep: an update has been made (the start is past)
        self.listening = False            # lockstep: the answers had a subscriber at the last START_PERIOD crossing
        self.last_batch = None            # lockstep: ROS time (s) of the latest robot_poses
        self.subs = node_common.subscribe_robot_poses(cfg, self._take,
                                                      after=self._on_batch if cfg.team_goals else None)
        node_common.advertise_formation_services(
            cfg, DIM, lambda: (self.formation_name, self.z, self.theta), self._change)
        self.hold = Hold()
        node_common.advertise_pause(self.hold, self.lock, self._seen)
        self.last_tick = None
        self.last_progress = None         # ROS time of the last progress line
        self.publish_status(rospy.Time.now())

    # --- state changes (under the lock) ---------------------------------------------------
    def _select(self, name, z, theta):
        self.formation_name = name
        self.z = z
        self.theta = theta
        self.r = algorithm.rotation_2d(theta)
        self.b = algorithm.b_matrix(self.a, z)
        self.started = None               # ROS time of this formation's first update with every pose
        self.below_since = None           # ROS time the shape error last went under the tolerance
        self.reached = False              # under the tolerance for HOLD s, now
        self.reached_once = False         # logged 'reached in' for this formation

    def _take(self, i, x, y, frame_id, stamp):
        """Agent i's robot pose (x, y in ``frame_id``, stamped ``stamp``), checked."""
        name = self.cfg.agents[i]
        why = config.pose_problem(x, y, frame_id, self.cfg.frame_id, self.cfg.workspace)
        if why is not None:
            # each kind throttled on its own: one fault must not hide another
            every(5.0, (id(self), 'pose', why[0]), rospy.logwarn, 'ignoring %s/robot_pose: %s' % (name, why[1]))
            return
        stamp = (stamp if not stamp.is_zero() else rospy.Time.now()).to_sec()
        with self.lock:
            self.positions[i] = (x, y)
            last = self.latest.note(i, stamp, time.monotonic())
            if last is not None and stamp < last:
                every(5.0, (id(self), 'backwards', name), rospy.logwarn,
                      '%s/robot_pose stamp went backwards (%.3f -> %.3f s): taking the newer message'
                      % (name, last, stamp))

    def _seen(self):
        """Under the lock: index -> position of every agent whose pose is in."""
        return {i: self.positions[i] for i in range(self.cfg.n) if i in self.latest}

    def _change(self, name, z, theta):
        """A formation or a rotation asked for (the services): active at once, and in ~status."""
        with self.lock:
            self._select(name, z, theta)
            self.change += 1
        self.publish_status(rospy.Time.now())

    # --- the periodic update ----------------------------------------------------------------
    def _on_batch(self, msg):
        """Lockstep: one robot_poses taken in; an update if its stamp crosses a period (the first
        only at a crossing of START_PERIOD), and the answer on ~team_goals either way."""
        stamp = msg.header.stamp
        ns = stamp.to_nsec()
        with self.lock:
            self.last_batch = stamp.to_sec(), time.monotonic()
            last = self.last_tick
        due = self.crossings.step(ns)
        start = False
        if self.start_crossings.step(ns):
            # the first update only once robot_nodes has been listening to the answers since the
            # crossing before: an answer with the first goals must not go out to no one (a loaded
            # machine's connection can take a while), and robot_nodes must wait for it
            listening = self.answers.get_num_connections() > 0
            start, self.listening = self.listening and listening, listening
        # a robot_poses older than a fallback tick already made (it came late): no update from it,
        # which would look like time going back; a restart goes back by far more
        late = last is not None and stamp < last and (last - stamp).to_sec() < 1.0
        goals = None
        try:
            if due and not late and (self.updated or start):
                goals = self.tick(now=stamp)
                self.updated = self.updated or goals is not None
            self.answers.publish(self._answer(stamp, goals))
        except rospy.ROSException:
            if not rospy.is_shutdown():   # a publisher closed by the shutdown: no fault
                raise

    def _answer(self, stamp, goals):
        """The ~team_goals answer to the robot_poses stamped ``stamp``: ``goals`` (n, 2) or None."""
        answer = TeamPoses()
        answer.header.stamp = stamp
        answer.header.frame_id = self.cfg.frame_id
        if goals is not None:
            for name, (x, y) in zip(self.cfg.agents, goals.tolist()):
                answer.names.append(name)
                answer.poses.append(Pose2D(x, y, 0.0))
                answer.stamps.append(stamp)
        return answer

    def on_timer(self, event=None):
        """The timer's update: every period, or in lockstep only while no robot_poses comes (for
        FALLBACK_PERIODS periods of ROS time and FALLBACK_WALL s of wall time both: a loaded
        machine's formation node may lag a fast clock, and an update of the timer's then
        would make the next robot_poses look late)."""
        if self.answers is not None:
            with self.lock:
                last = self.last_batch
            if last is not None:
                ros_age = rospy.Time.now().to_sec() - last[0]
                if 0.0 <= ros_age < FALLBACK_PERIODS / self.cfg.rate or time.monotonic() - last[1] < FALLBACK_WALL:
                    return
        self.tick()

    def tick(self, now=None):
        """One update: equation (1) on the latest poses, when every agent's pose is in and fresh,
        at ROS time ``now`` (default: now). Returns the goals (n, 2), or None when none went out."""
        now = rospy.Time.now() if now is None else now
        with self.lock:
            changed = self._check_time(now)
            waiting = [a for i, a in enumerate(self.cfg.agents) if i not in self.latest]
            silent = [(self.cfg.agents[i], age) for i, age in
                      self.latest.silent(range(self.cfg.n), now.to_sec(), time.monotonic())]
            changed |= self._track_agents(waiting, silent)
            if waiting or silent:
                goals = None
            else:
                p = self.positions.copy()
                if self.hold.paused:
                    goals = np.array([self.hold.goal(i, p[i]) for i in range(self.cfg.n)])
                else:
                    goals = algorithm.update(p, self.a, self.b, self.cfg.h, self.r)
                    if self.cfg.workspace is not None:
                        goals = self._clamp(goals)
                self.error = algorithm.shape_error(p, self.z, self.r)
                if self.started is None:
                    self.started = now
                    changed = True
                changed |= self._track_reached(now, self.error)
                far = np.hypot(*(goals - p).T)
        if goals is not None:
            # lockstep: the nodes that read the answers (robot_nodes) have these goals in them
            skip = {c.endpoint_id for c in getattr(self.answers.impl, 'connections', ())} if self.answers else ()
            for i, pub in enumerate(self.goal_pubs):
                msg = PoseStamped()
                msg.header.stamp = now
                msg.header.frame_id = self.cfg.frame_id
                msg.pose.position.x, msg.pose.position.y = goals[i]
                msg.pose.orientation.w = 1.0
                if skip:
                    publish_except(pub, msg, skip)
                else:
                    pub.publish(msg)
            self.error_pub.publish(Float64(self.error))
            self._progress(now, far)
        if changed or self.last_status is None or (now - self.last_status).to_sec() >= STATUS_PERIOD \
                or now < self.last_status:
            self.publish_status(now)
        return goals

    def _check_time(self, now):
        """A simulator restart takes ROS time back: the poses from before it are forgotten."""
        back = self.last_tick is not None and now < self.last_tick
        if back:
            rospy.logwarn('ROS time moved backwards (%.3f -> %.3f s): forgetting every pose'
                          % (self.last_tick.to_sec(), now.to_sec()))
            self.latest.forget()
            self.hold.forget()
            self.started = None
            self.below_since = None
            self.reached = False
            self.updated = False
        self.last_tick = now
        return back

    def _track_agents(self, waiting, silent):
        """Logs agents that are awaited, fall silent or come back; True when the sets changed."""
        names = [s[0] for s in silent]
        changed = waiting != self.waiting or names != self.silent
        if waiting:
            every(5.0, (id(self), 'waiting'), rospy.loginfo, 'waiting for robot_pose from: %s' % ', '.join(waiting))
        elif self.waiting:
            rospy.loginfo('every robot_pose is in: goals start')
        gone = [s for s in silent if s[0] not in self.silent]
        # An agent whose robot_pose publisher has left was stopped (a shutdown, or a crash that
        # roslaunch reports itself): worth an INFO. Silence on a live connection is a fault.
        left = [s for s in gone if self.subs[self.cfg.agents.index(s[0])].get_num_connections() == 0]
        stalled = [s for s in gone if s not in left]
        if left:
            rospy.loginfo('robot_pose publisher gone (node stopped) for: %s; goals stopped'
                          % ', '.join(s[0] for s in left))
        if stalled:
            rospy.logwarn('no robot_pose for more than %.1f s from: %s; goals stopped'
                          % (self.cfg.stale_timeout, ', '.join('%s (%.1f s)' % s for s in stalled)))
        elif names and not gone:
            live = [a for a in names if self.subs[self.cfg.agents.index(a)].get_num_connections() > 0]
            if live:
                every(5.0, (id(self), 'silent'), rospy.logwarn, 'goals stopped: silent agents %s' % ', '.join(live))
        back = [a for a in self.silent if a not in names]
        if back:
            rospy.loginfo('robot_pose back from: %s%s' % (', '.join(back), '' if names else '; goals resume'))
        self.waiting, self.silent = waiting, names
        return changed

    def _progress(self, now, far):
        """A progress line about once a second of ROS time while the formation forms, every
        PROGRESS_HELD s once it is reached (a formation held for minutes at 20x real time
        would otherwise fill a terminal with the same line)."""
        period = PROGRESS_HELD if self.reached else 1.0
        if self.last_progress is not None and 0.0 <= (now - self.last_progress).to_sec() < period:
            return
        self.last_progress = now
        k = int(np.argmax(far))
        rospy.loginfo("formation '%s': shape error %.3f m; farthest from its goal: %s, %.2f m"
                      % (self.formation_name, self.error, self.cfg.agents[k], far[k]))

    def _clamp(self, goals):
        clamped = config.clamp_goals(goals, self.cfg.workspace)
        moved = [self.cfg.agents[i] for i in np.flatnonzero((clamped != goals).any(axis=1))]
        if moved:
            every(5.0, (id(self), 'clamped'), rospy.logwarn,
                  config.clamp_warning('goals of %s lie' % ', '.join(moved), self.cfg.workspace))
        return clamped

    def _track_reached(self, now, err):
        """Reached: the shape error under the tolerance for HOLD s. True when that changed."""
        if err >= self.cfg.reached_tolerance:
            self.below_since = None
            if self.reached:
                self.reached = False
                rospy.loginfo("formation '%s' left: shape error %.3f m" % (self.formation_name, err))
                return True
            return False
        if self.below_since is None:
            self.below_since = now
        if self.reached or (now - self.below_since).to_sec() < HOLD:
            return False
        self.reached = True
        took = (self.below_since - self.started).to_sec()
        if not self.reached_once:
            self.reached_once = True
            rospy.loginfo("formation '%s' reached in %.1f s (shape error %.3f m)" % (self.formation_name, took, err))
        else:
            rospy.loginfo("formation '%s' held again (shape error %.3f m)" % (self.formation_name, err))
        return True

    def publish_status(self, now):
        """The latched ~status: the node's state as a message (see FormationStatus.msg)."""
        with self.lock:
            st = node_common.status_message(
                now, self.cfg.frame_id, self.formation_name, self.theta, self.z, self.cfg.agents,
                self.error, self.started, self.below_since if self.reached else None, self.change,
                self.waiting, self.silent, self.cfg.workspace)
            self.last_status = now
        self.status_pub.publish(st)


def read_config():
    """The node's private parameters, validated; logs fatal and exits non-zero when refused."""
    return node_common.read_private_config(config.KNOWN, lambda p: config.from_params(p, dim=DIM),
                                           'formation_stabilization')


def main():
    """Runs the node until shutdown."""
    rospy.init_node('formation_stabilization')
    cfg = read_config()
    for name in cfg.anchors:
        rospy.loginfo('agent %s has no neighbours: it holds its position and anchors the formation' % name)
    rho = algorithm.contraction(cfg.adjacency, cfg.h)
    best = algorithm.optimal_h(cfg.adjacency)
    rospy.loginfo("formation_stabilization: %d agents, formation '%s', h=%g (contraction %.3f per step; "
                  "%s), theta=%g, %g Hz"
                  % (cfg.n, cfg.formation, cfg.h, rho, best.describe(), cfg.theta, cfg.rate))
    node = FormationNode(cfg)
    rospy.loginfo('adjacency: %d edges, %s' % (algorithm.edge_count(node.a), 'sparse (CSR)'
                                              if algorithm.is_sparse(node.a) else 'dense'))
    # reset=True: a simulator restart takes ROS time back; the timer then starts afresh (and
    # tick() forgets the poses from before it) instead of stopping.
    rospy.Timer(rospy.Duration(1.0 / cfg.rate), node.on_timer, reset=True)
    if cfg.team_goals:
        rospy.loginfo('lockstep: an update on each %s crossing a period, every one answered on %s'
                      % (cfg.robot_poses, cfg.team_goals))
    rospy.spin()
