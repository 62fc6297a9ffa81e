"""The safety_filter node: every controller's wanted command in, collision-free cmd_vel out.

A central node, like the formation node: it sees every agent's robot_pose, and at ``~rate`` it
filters the latest wanted command of every agent through one safety barrier QP
(formation_safety.central) and publishes the result on the agent's cmd_vel. The launch
files put it between first_turn_then_move (remapped to publish cmd_vel_wanted) and the robot
when ``safety:=true``.

Private parameters (defaults):
    ~agents           list of agent names (default: those of the formation node's latched
                      ~status, waited for 60 s)
    ~safety_distance  m between two robots' centres that is never crossed (0.5)
    ~look_ahead       m, the point ahead of each robot the barriers act on (0.1)
    ~gamma            1/s, barrier gain; gamma / ~rate <= 1 (5.0)
    ~buffer           m added to the look-ahead points' distance: pose and command lag, turning (0.1)
    ~wall_margin      m kept between a robot's centre and every wall (0.25)
    ~max_linear       m/s, ~max_angular rad/s: caps of the filtered command (0.5, 1.5: the controller's)
    ~bias             right swerve per unit approach speed near a neighbour, breaks deadlocks (3.0)
    ~bias_range       m beyond the barrier distance where the swerve starts (0.3)
    ~escape_after     s a robot that wants to move may be held still before it backs away from
                      its nearest neighbour (1.0; 0: never): the swerve's own deadlocks
    ~escape_time      s it backs away at half ~max_linear, the barriers kept (default: the time to
                      back off 0.25 m, 1.0 s at 0.5 m/s)
    ~workspace        [xmin, ymin, xmax, ymax] of the walls, m: the arena (default: the
                      workspace of the formation node's ~status, the config's; one of the two is
                      required)
    ~rate             filter steps per second, ROS time (20.0)
    ~command_timeout  s: an agent whose wanted command is older is not ours (1.0): nothing is
                      published for it (a paused controller, a person driving) and it counts as
                      a still obstacle
    ~pose_timeout     s: an agent whose pose is older gets zero velocity (1.0)
    ~blocked_after    s a robot that wants to move may be held still before it is reported (5.0)
    ~frame_id         frame of robot_pose (world)
    ~input_wait       wall s, simulated time only: before a step, wait up to this long for each
                      controller that kept its rate until now to send its command of this
                      period (0.25; 0: never wait). A simulator that keeps pace with this node's
                      cmd_vel (headless_turtlesim ~pace) then keeps pace with the controllers
                      behind it too; without it, a controller late on a loaded machine had its
                      last command filtered again, and real_time_factor 0 gave other results
                      than 1x. A controller that misses the wait is not waited for again until
                      its next command (a paused one costs one wait). Poses are waited for the
                      same way.

A pose's stamp gives its age, and each pair's barrier distance grows by max_linear times the
sum of the two ages (SafetyFilter.filter's ``ages``, as in the per-robot filter): a pose_conv
late on a loaded machine made the central filter take 0.1-0.3 s old poses for current ones
(swap8 in a bare root's make test: 0.378 m against 0.5 m).

Per agent (relative names): subscribes <agent>/robot_pose (geometry_msgs/PoseStamped) and
<agent>/cmd_vel_wanted (geometry_msgs/Twist); publishes <agent>/cmd_vel (geometry_msgs/Twist).
Publishes ~closest_approach (std_msgs/Float64, m between the two closest centres, every step)
and ~blocked (std_msgs/String, latched: the agents held still for ~blocked_after, comma
separated, empty when none).
"""
import math
import sys
import threading
import time

import numpy as np
import rospy
from geometry_msgs.msg import PoseStamped, Twist
from std_msgs.msg import Float64, String

from formation_common import estop
from formation_common import params as checks
from formation_common.geometry import planar_pose
from formation_common.status import configured_team
from formation_common.tick import run_ticks
from formation_common.throttle import every
import formation_safety as safety
from formation_safety.defaults import read_params as filter_params

LOG_PERIOD = 5.0

# command_timeout is turtlesim's own command timeout: an agent we stop driving keeps its last
# command that long in the simulator, so it only counts as a still obstacle after it.
NODE_DEFAULTS = dict(rate=20.0, command_timeout=1.0, pose_timeout=1.0, blocked_after=5.0, input_wait=0.25)


class SafetyFilterNode:
    """Latest pose and wanted command of every agent; one filter step per tick."""

    def __init__(self, agents, filt, opts, frame_id):
        self.agents = agents
        self.filt = filt
        self.opts = opts
        self.frame_id = frame_id.lstrip('/')
        n = len(agents)
        self.lock = threading.Lock()
        self.arrived = threading.Condition(self.lock)   # a wanted command came
        self.waited_out = set()     # agents that missed a wait: not waited for until they send again
        self.waited_out_pose = set()   # the same for poses
        self.poses = np.zeros((n, 3))
        self.pose_t = [None] * n
        self.wanted = np.zeros((n, 2))
        self.wanted_t = [None] * n
        self.last_tick = None
        self.pace_inputs = opts['input_wait'] > 0 and not rospy.rostime.is_wallclock()
        self.monitor = safety.Blocked(n, filt.look_ahead, after=opts['blocked_after'])
        self.cmd_pubs = [rospy.Publisher('%s/cmd_vel' % a, Twist, queue_size=1) for a in agents]
        self.closest_pub = rospy.Publisher('~closest_approach', Float64, queue_size=1)
        self.blocked_pub = rospy.Publisher('~blocked', String, queue_size=1, latch=True)
        self.blocked_pub.publish(String(''))
        self.estop = estop.listener()
        self.blocked = set()
        self.subs = []
        for i, a in enumerate(agents):
            self.subs.append(rospy.Subscriber('%s/robot_pose' % a, PoseStamped, self.on_pose, i, queue_size=1))
            self.subs.append(rospy.Subscriber('%s/cmd_vel_wanted' % a, Twist, self.on_wanted, i, queue_size=1))

    def on_pose(self, msg, i):
        pose = planar_pose(msg, self.frame_id)
        if pose is None:
            every(LOG_PERIOD, (id(self), 'pose', i), rospy.logwarn, 'safety_filter: ignoring a %s/robot_pose '
                  'in frame %r or with a non-finite pose' % (self.agents[i], msg.header.frame_id))
            return
        now = rospy.Time.now().to_sec()
        stamp = msg.header.stamp.to_sec()
        with self.lock:
            self.poses[i] = pose
            # the pose's own time (pose_conv's stamp; a motion-capture frame's), not its arrival:
            # its age inflates the barriers (SafetyFilter.filter's ages). A zero stamp or one
            # from the future (another clock) counts as taken on arrival.
            self.pose_t[i] = stamp if 0.0 < stamp <= now else now
            self.waited_out_pose.discard(i)
            self.arrived.notify_all()

    def on_wanted(self, msg, i):
        v, w = msg.linear.x, msg.angular.z
        if not (math.isfinite(v) and math.isfinite(w)):
            every(LOG_PERIOD, (id(self), 'wanted', i), rospy.logwarn,
                  'safety_filter: ignoring a non-finite %s/cmd_vel_wanted' % self.agents[i])
            return
        with self.lock:
            self.wanted[i] = (v, w)
            self.wanted_t[i] = rospy.Time.now().to_sec()
            self.waited_out.discard(i)
            self.arrived.notify_all()

    @staticmethod
    def _due(times, waited_out, now, period):
        """The agents whose input (at ``times``) came within the previous period and not yet in
        this one, but for those in ``waited_out``."""
        return [i for i, t in enumerate(times)
                if t is not None and i not in waited_out and period < now - t <= 2 * period]

    def _wait_for_inputs(self, now):
        """Under the lock, simulated time: wait (``~input_wait`` wall s at most) until every
        controller whose last command came within the previous period has sent this period's,
        and every pose that was this fresh is again (a pose_conv late on a loaded machine: the
        simulator, paced by our cmd_vel, would otherwise step on while we filter old poses)."""
        period = 1.0 / self.opts['rate']
        deadline = time.monotonic() + self.opts['input_wait']
        while not rospy.is_shutdown():
            behind = self._due(self.wanted_t, self.waited_out, now, period)
            late = self._due(self.pose_t, self.waited_out_pose, now, period)
            if not behind and not late:
                return
            left = deadline - time.monotonic()
            if left <= 0:
                self.waited_out.update(behind)
                self.waited_out_pose.update(late)
                return
            self.arrived.wait(left)

    def tick(self):
        now = rospy.Time.now().to_sec()
        with self.lock:
            if self.last_tick is not None and now < self.last_tick:
                rospy.logwarn('safety_filter: ROS time moved backwards: forgetting every pose and command')
                self.pose_t = [None] * len(self.agents)
                self.wanted_t = [None] * len(self.agents)
            self.last_tick = now
            if self.pace_inputs:
                self._wait_for_inputs(now)
            # an agent whose pose is old is still an obstacle where it was last seen (it gets zero
            # velocity, so it should still be there); one never seen is nowhere we know of
            seen = np.array([t is not None for t in self.pose_t])
            fresh = np.array([t is not None and now - t <= self.opts['pose_timeout'] for t in self.pose_t])
            active = np.array([t is not None and now - t <= self.opts['command_timeout'] for t in self.wanted_t])
            poses, wanted = self.poses[seen].copy(), self.wanted[seen].copy()
            ages = np.array([now - t for t in self.pose_t if t is not None])
        out = np.zeros((len(self.agents), 2))
        if seen.any():
            res = self.filt.filter(poses, wanted, (active & fresh)[seen], now=now,
                                   ids=[self.agents[i] for i in np.flatnonzero(seen)], ages=ages)
            out[seen] = res.cmd
            out[~fresh] = 0.0
            self._report(now, np.flatnonzero(seen), poses, np.where((active & fresh)[seen, None], wanted, 0.0), res)
        blind = np.flatnonzero(active & ~fresh)
        if len(blind):
            # Not yet seen (start-up) or its publisher gone (a stopped node, as at shutdown):
            # INFO. Stale on a live connection: a fault worth a WARN.
            stalled = [self.agents[i] for i in blind
                       if seen[i] and self.subs[2 * i].get_num_connections() > 0]
            quiet = [self.agents[i] for i in blind if self.agents[i] not in stalled]
            if stalled:
                every(LOG_PERIOD, (id(self), 'stalled'), rospy.logwarn,
                      'safety_filter: no fresh robot_pose from %s: zero velocity' % ', '.join(stalled))
            if quiet:
                every(LOG_PERIOD, (id(self), 'quiet'), rospy.loginfo,
                      'safety_filter: no robot_pose (yet, or its node stopped) from %s: zero velocity' % ', '.join(quiet))
        stop = estop.halted(self.estop)   # the lab's emergency stop (zero until released), or shutdown
        for i in np.flatnonzero(active):
            cmd = Twist()
            if not stop:
                cmd.linear.x, cmd.angular.z = out[i]
            self.cmd_pubs[i].publish(cmd)

    def _report(self, now, idx, poses, wanted, res):
        d, a, b = self.filt.closest_approach(poses)
        if math.isfinite(d):
            self.closest_pub.publish(Float64(d))
        names = [self.agents[idx[k]] for k in np.flatnonzero(res.acted & (np.abs(wanted).max(axis=1) > 0))]
        if names:
            every(LOG_PERIOD, (id(self), 'acted'), rospy.loginfo,
                  'safety_filter: changed the commands of %s (closest approach %.2f m, %s-%s)'
                  % (', '.join(names), d, self.agents[idx[a]], self.agents[idx[b]]))
        if res.escaping:
            every(LOG_PERIOD, (id(self), 'escaping'), rospy.loginfo,
                  'safety_filter: %s held still for %.1f s: backing away from the nearest neighbour'
                  % (', '.join(self.agents[idx[k]] for k in res.escaping), self.filt.escape_after))
        if res.stopped:
            every(LOG_PERIOD, (id(self), 'stopped'), rospy.logwarn,
                  'safety_filter: no safe command for %s (already closer than allowed): stopped'
                  % ', '.join(self.agents[idx[k]] for k in res.stopped))
        # the monitor keeps one slot per agent: agents not seen yet count as not held
        full = np.zeros((len(self.agents), 3)), np.zeros((len(self.agents), 2)), np.zeros((len(self.agents), 2))
        full[0][idx], full[1][idx], full[2][idx] = poses, wanted, res.cmd
        for k in self.monitor.update(now, *full):
            rospy.logwarn('safety_filter: %s has been held still for %.1f s although it wants to move'
                          % (self.agents[k], self.opts['blocked_after']))
        held = {self.agents[k] for k, t in enumerate(self.monitor.held_for(now)) if t >= self.opts['blocked_after']}
        if held != self.blocked:
            self.blocked = held
            self.blocked_pub.publish(String(','.join(sorted(held))))

    def time_jumped(self):
        """For run_ticks: ROS time went back (a restarted simulator); the next tick() sees it
        and forgets every pose and command."""

    def stop(self):
        """One zero command to every agent we drive, at shutdown."""
        with self.lock:
            mine = [i for i, t in enumerate(self.wanted_t) if t is not None]
        for i in mine:
            self.cmd_pubs[i].publish(Twist())


def read_params():
    """The node's private parameters, checked; logfatal naming each bad one, then exit 1."""
    agents, ws = configured_team()
    fparams = filter_params(lambda name, default: rospy.get_param('~' + name, default))
    opts = {k: rospy.get_param('~' + k, v) for k, v in NODE_DEFAULTS.items()}
    frame_id = rospy.get_param('~frame_id', 'world')
    problems = checks.named('~', [('agents', checks.names(agents))] + safety.validate(fparams)
                            + checks.positive_numbers(opts, or_zero=('input_wait',))
                            + [('workspace', 'required (the arena [xmin, ymin, xmax, ymax], m): neither ~workspace nor the formation status has one' if ws is None else checks.workspace(ws)), ('frame_id', checks.frame(frame_id))])
    if not problems and fparams['gamma'] / opts['rate'] > 1.0:
        problems.append(('~gamma', 'gamma / rate must be <= 1 for the barrier to hold between steps, '
                         'got %g / %g' % (fparams['gamma'], opts['rate'])))
    if problems:
        for name, reason in problems:
            rospy.logfatal('safety_filter: bad parameter %s: %s' % (name, reason))
        sys.exit(1)
    return agents, safety.SafetyFilter(world=ws, **fparams), {k: float(v) for k, v in opts.items()}, frame_id


def main():
    """Runs the safety_filter node until shutdown (see the module docstring)."""
    rospy.init_node('safety_filter')
    agents, filt, opts, frame_id = read_params()
    node = SafetyFilterNode(agents, filt, opts, frame_id)
    rospy.on_shutdown(node.stop)
    rospy.loginfo('safety_filter: %d agents, safety distance %.2f m (look-ahead %.2f m, walls %.2f m), %.0f Hz'
                  % (len(agents), filt.safety_distance, filt.look_ahead, filt.wall_margin, opts['rate']))
    # The simulator keeps pace with this node's cmd_vel (~pace): ticks without rospy.Rate's
    # slips (formation_common.tick.TickRate); a simulator restart takes ROS time back and
    # the loop starts afresh.
    threading.Thread(target=run_ticks, args=([node], opts['rate']), name='ticks', daemon=True).start()
    rospy.spin()
