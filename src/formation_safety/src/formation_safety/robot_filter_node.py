"""The robot_safety_filter node: one robot's own barrier certificate, where its command leaves for
its base (formation_safety.decentralized).

Runs in the robot's namespace, beside its controller (agent.launch, robot.launch, or inside
robot_nodes with ``one_process:=true``). Every wanted command is filtered at once, with the
robot's latest own pose and its neighbours' latest poses, and published on cmd_vel: no tick of
its own, so no extra wait between the controller and the base. Nothing is published while no
wanted command comes: a robot whose controller or filter stops gets no command, and its base
stops by its own command timeout (turtlesim's 1 s, a Kobuki's 0.6 s).

Private parameters (defaults):
    ~workspace        [xmin, ymin, xmax, ymax] of the walls, m: the arena (required)
    ~range            m within which neighbours count (default: the distance two robots at the
                      caps close in three 50 ms periods, plus the barrier distance and the bias
                      range: formation_safety.decentralized.default_range; about 1.3 m)
    ~pose_timeout     s: a neighbour's pose older than this makes it a stale, inflated obstacle
                      taken whole; this robot's own, a stop (1.0)
    ~safety_distance, ~look_ahead, ~gamma, ~buffer, ~wall_margin, ~max_linear, ~max_angular,
    ~bias, ~bias_range, ~escape_after, ~escape_time
                      the barrier's tuning, as safety_filter's (formation_safety.defaults)
    ~blocked_after    s held still although it wants to move before it is reported (5.0)
    ~name             this robot's name among the team's poses (default: the last part of the
                      node's namespace, e.g. turtle2)
    ~frame_id         frame of robot_pose and of the team's poses (world)

Subscribes (relative names, remappable): robot_pose (geometry_msgs/PoseStamped, this robot's),
cmd_vel_wanted (geometry_msgs/Twist, from the controller), team_poses (formation_msgs/TeamPoses,
every robot's pose: the launch files remap it to /team_poses). Publishes cmd_vel
(geometry_msgs/Twist), ~closest (std_msgs/Float64, m from this robot's centre to its nearest
neighbour's, at each command) and ~blocked (std_msgs/Bool, latched).
"""
import math
import sys
import threading

import numpy as np
import rospy
from geometry_msgs.msg import PoseStamped, Twist
from std_msgs.msg import Bool, Float64
from formation_common import estop
from formation_common.tick import loop_publisher

from formation_common import params as checks
from formation_common.geometry import planar_pose
from formation_common.throttle import every
from formation_msgs.msg import TeamPoses
from formation_safety.decentralized import RobotFilter
from formation_safety.defaults import read_params as filter_params, validate

LOG_PERIOD = 5.0
# a pose's age (s) is rounded to the microsecond: stamps are whole nanoseconds, but their
# difference in floating point carries the rounding of the two times' magnitudes, so the same
# age a minute into a run and a second into it would differ in the last bit, and with it the
# barrier's distance and every command after (two runs of one seed, started at different
# simulated times, parted so: doc/pacing.md section 15)
AGE_DIGITS = 6
NODE_DEFAULTS = dict(pose_timeout=1.0, blocked_after=5.0)


class TeamCache:
    """The latest pose of every robot from team_poses: one subscription, shared by every filter
    of a process (robot_nodes hosts a hundred; one TeamPoses each would be a hundred
    deserialisations of every message). A robot missing from one message stays where it was last
    seen, with its old stamp."""

    def __init__(self, topic='team_poses', frame_id='world', label='safety_filter', subscribe=True):
        self.frame_id, self.label = frame_id.lstrip('/'), label
        self.lock = threading.Lock()
        # every robot seen: its row in ``table`` (x, y, theta, stamp s), rows in the order of
        # the names. An array, not a dict: each of a hundred filters takes every other robot's row
        # at each of its commands, and a list of tuples turned into an array there was a tenth of
        # robot_nodes' time at 100 turtles (py-spy, 2026-12-24). By name, not in the order first
        # seen: turtles spawned at once join the simulator in any order, and the neighbours'
        # order decides the last bit of the filter's sums (two runs of one seed parted so)
        self.index = {}
        self.table = np.zeros((0, 4))
        self.sub = rospy.Subscriber(topic, TeamPoses, self.on_team, queue_size=1) if subscribe else None

    def on_team(self, msg):
        if msg.header.frame_id.lstrip('/') != self.frame_id or not (len(msg.names) == len(msg.poses) == len(msg.stamps)):
            every(LOG_PERIOD, (self.label, 'team_poses', id(self)), rospy.logwarn,
                  '%s: ignoring a team_poses in frame %r, or with %d names, %d poses and %d stamps'
                  % (self.label, msg.header.frame_id, len(msg.names), len(msg.poses), len(msg.stamps)))
            return
        team = [(name, (p.x, p.y, p.theta, t.to_sec())) for name, p, t in zip(msg.names, msg.poses, msg.stamps)
                if math.isfinite(p.x) and math.isfinite(p.y) and math.isfinite(p.theta)]
        with self.lock:
            table = self.table
            new = [name for name, _ in team if name not in self.index]
            if new:
                names = sorted(set(self.index) | set(new))
                index = {n: i for i, n in enumerate(names)}
                grown = np.zeros((len(names), 4))
                if len(self.index):
                    grown[[index[n] for n in self.index]] = table[list(self.index.values())]
                self.index, table = index, grown
            else:
                table = table.copy()         # a filter may still be reading the old one
            if team:
                table[[self.index[name] for name, _ in team]] = [row for _, row in team]
            self.table = table

    def others(self, name, now):
        """(k, 4) array of (x, y, theta, age s) of every robot but ``name``."""
        with self.lock:
            table, k = self.table, self.index.get(name)
        out = table.copy() if k is None else np.delete(table, k, axis=0)
        out[:, 3] = np.maximum(0.0, np.round(now - out[:, 3], AGE_DIGITS))
        return out


class RobotFilterNode:
    """One robot's filter between its controller and its base. ``topics``: the names of
    robot_pose, cmd_vel_wanted, team_poses and cmd_vel (relative by default); ``private``: the
    prefix of ~closest and ~blocked; ``local_wanted``: the controller is in this process and
    calls on_wanted itself (robot_nodes), so no cmd_vel_wanted subscription; ``local_pose``
    likewise for robot_pose; ``team``: a TeamCache shared with other filters (default: its own).
    ``clock``: a callable giving the time (s) each command is filtered at (default ROS time now);
    robot_nodes' event ticks give the round's stamp, so that a pose's age does not depend on
    how far the pipelined simulator's clock has run on meanwhile."""

    def __init__(self, name, filt, frame_id, blocked_after, topics=None, private='~', label='safety_filter',
                 local_wanted=False, local_pose=False, team=None):
        names = dict(robot_pose='robot_pose', cmd_vel_wanted='cmd_vel_wanted', team_poses='team_poses',
                     cmd_vel='cmd_vel')
        names.update(topics or {})
        self.name, self.filt, self.frame_id = name, filt, frame_id.lstrip('/')
        self.blocked_after, self.label = blocked_after, label
        self.clock = None
        self.lock = threading.Lock()
        self.pose, self.pose_t = None, None
        self.blocked = False
        self.cmd_pub = loop_publisher(names['cmd_vel'], Twist)
        self.closest_pub = rospy.Publisher(private + 'closest', Float64, queue_size=1)
        self.blocked_pub = rospy.Publisher(private + 'blocked', Bool, queue_size=1, latch=True)
        self.blocked_pub.publish(Bool(False))
        self.estop = estop.listener()
        self.team = team or TeamCache(names['team_poses'], self.frame_id, label)
        self.subs = []
        if not local_pose:
            self.subs.append(rospy.Subscriber(names['robot_pose'], PoseStamped, self.on_pose, queue_size=1))
        if not local_wanted:
            self.subs.append(rospy.Subscriber(names['cmd_vel_wanted'], Twist, self.on_wanted_msg, queue_size=1))

    def _warn(self, key, text, log=None):
        # throttled per object and kind: in robot_nodes one robot's warning must not hide another's
        every(LOG_PERIOD, (self.label, key, id(self)), log or rospy.logwarn, '%s: %s' % (self.label, text))

    def on_pose(self, msg):
        pose = planar_pose(msg, self.frame_id)
        if pose is None:
            self._warn('pose', 'ignoring a robot_pose in frame %r or with a non-finite pose' % msg.header.frame_id)
            return
        with self.lock:
            self.pose, self.pose_t = pose, msg.header.stamp.to_sec()

    def on_wanted_msg(self, msg):
        self.on_wanted(msg.linear.x, msg.angular.z)

    def on_wanted(self, v, w):
        """Filter one wanted command and publish it on cmd_vel."""
        if not (math.isfinite(v) and math.isfinite(w)):
            self._warn('wanted', 'ignoring a non-finite cmd_vel_wanted')
            return
        if estop.halted(self.estop):   # the lab's emergency stop (zero until released), or shutdown
            self.publish(0.0, 0.0)
            return
        now = rospy.Time.now().to_sec() if self.clock is None else self.clock()
        with self.lock:
            pose, pose_t = self.pose, self.pose_t
        others = self.team.others(self.name, now)
        if pose is None:
            # the start-up (the robot not yet spawned or localised), as the formation node's
            # "waiting for robot_pose": no fault, and the emergency stop watches a silent robot
            self._warn('no_pose', 'waiting for its first robot_pose: zero velocity until then', rospy.loginfo)
            self.publish(0.0, 0.0)
            return
        res = self.filt.filter(pose, (v, w), others, now=now, pose_age=max(0.0, round(now - pose_t, AGE_DIGITS)))
        self.publish(*res.cmd)
        if math.isfinite(res.closest):
            self.closest_pub.publish(Float64(res.closest))
        if res.stopped and now - pose_t > self.filt.pose_timeout:
            self._warn('stale', 'own robot_pose %.1f s old: zero velocity' % (now - pose_t))
        elif res.stopped:
            self._warn('stopped', 'no safe command (already closer than allowed): stopped')
        blocked = self.filt.blocked_for(now) >= self.blocked_after
        if blocked != self.blocked:
            self.blocked = blocked
            self.blocked_pub.publish(Bool(blocked))
            if blocked:
                self._warn('blocked', 'held still for %.1f s although it wants to move' % self.blocked_after)

    def publish(self, v=0.0, w=0.0):
        cmd = Twist()
        cmd.linear.x, cmd.angular.z = float(v), float(w)
        self.cmd_pub.publish(cmd)


def read_params(get, prefix='~'):
    """(filter, options, problems) from a getter ``get(name, default)`` of this robot's private
    parameters; problems is a list of (parameter, reason)."""
    fparams = filter_params(get)
    opts = {k: get(k, v) for k, v in NODE_DEFAULTS.items()}
    ws, rng = get('workspace', None), get('range', None)
    frame_id = get('frame_id', 'world')
    problems = validate(fparams) + checks.positive_numbers(opts)
    problems.append(('workspace', 'required (the arena [xmin, ymin, xmax, ymax], m)' if ws is None
                     else checks.workspace(ws)))
    if rng is not None:
        problems.append(('range', checks.number(rng, above=0.0)))
    problems.append(('frame_id', checks.frame(frame_id)))
    problems = [(prefix + n, r) for n, r in problems if r]
    if problems:
        return None, None, problems
    filt = RobotFilter(ws, range=rng, pose_timeout=float(opts['pose_timeout']), **fparams)
    return filt, dict(blocked_after=float(opts['blocked_after']), frame_id=frame_id), []


def main():
    """Runs the robot_safety_filter node until shutdown (see the module docstring)."""
    rospy.init_node('safety_filter')
    filt, opts, problems = read_params(lambda n, d: rospy.get_param('~' + n, d))
    name = rospy.get_param('~name', rospy.get_namespace().strip('/').split('/')[-1])
    reason = checks.base_name(name)
    if reason:
        problems.append(('~name', reason + ' (set ~name, or run the node in the robot\'s namespace)'))
    if problems:
        for n, r in problems:
            rospy.logfatal('safety_filter: bad parameter %s: %s' % (n, r))
        sys.exit(1)
    RobotFilterNode(name, filt, opts['frame_id'], opts['blocked_after'])   # its subscriptions keep it
    rospy.loginfo('safety_filter: %s, safety distance %.2f m, neighbours within %.2f m, pose timeout %.1f s'
                  % (name, filt.safety_distance, filt.range, filt.pose_timeout))
    rospy.spin()
