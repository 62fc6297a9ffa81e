#!/usr/bin/env python3
"""rostest of the emergency stop (estop.test), watching every turtle's base command (cmd_vel, the
last layer's output in every safety mode) and the simulator's own poses:
  1. asked for (/set_emergency_stop true) while the turtles drive: every cmd_vel is zero from one
     control period (0.05 s simulated) after the request on, and no turtle moves, for 3 s, even
     with a non-zero cmd_vel_wanted fed to turtle0's filter all along (safety robot or central:
     the filter is the last layer and must hold); /emergency_stop is true; released, the square
     is reached;
  2. turtle2's localization killed (its pose_conv, SIGKILL): /emergency_stop turns true by itself
     within pose_timeout (plus a control period), naming turtle2 in ~reason; every cmd_vel is zero
     from a control period later on; a release is refused while turtle2 is silent, naming it.
     With ``~one_process`` (estop.test one_process:=true: robot_nodes fed from /team_poses, the
     emergency stop reading every robot_pose from the one /robot_poses) the localization silenced
     is robot_nodes, every robot's pose_conv at once, frozen (SIGSTOP) rather than killed: the
     stop trips within the same bounds and names turtle2 among them, and a release is refused;
     the zero commands are not checked there, since the process that would send them is the one
     frozen (its robots' bases stop by their command timeout: filter_kill.test)."""
import math
import os
import signal
import sys
import threading
import time
import unittest

import rospy
import rostest
from geometry_msgs.msg import Twist
from std_msgs.msg import Bool, String
from std_srvs.srv import SetBool
from turtlesim.msg import Pose

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from e2e_check import wait_formation  # noqa: E402
from respawn_check import pid_of  # noqa: E402
from formation_common.status import StatusWatcher  # noqa: E402
from formation_msgs.srv import SetFormation  # noqa: E402

PERIOD = 0.05          # s: the control period (controllers and filters at 20 Hz)
STEP = 0.016           # s: one simulator step (a command acts from the step after it arrives)
LOAD = 0.1             # s: a loaded machine's margin (make test -j2; measured quiet: 0.0 s after the stop)
BOUND = PERIOD + STEP + LOAD   # s simulated from the stop to the last non-zero command
CHECK = 0.05           # s: the emergency_stop node checks at 20 Hz
HOLD = 3.0             # s simulated the turtles must stand still
VICTIM = 'turtle2'


class Watch:
    """Every turtle's cmd_vel and pose, with the ROS time each came, and /emergency_stop."""

    def __init__(self, agents):
        self.lock = threading.Lock()
        self.cmds = {a: [] for a in agents}
        self.poses = {a: [] for a in agents}
        self.stops = []
        self.reason = ''
        self.subs = [rospy.Subscriber('/%s/cmd_vel' % a, Twist, self.on_cmd, a) for a in agents]
        self.subs += [rospy.Subscriber('/%s/pose' % a, Pose, self.on_pose, a) for a in agents]
        self.subs.append(rospy.Subscriber('/emergency_stop', Bool, self.on_stop))
        self.subs.append(rospy.Subscriber('/emergency_stop/reason', String, self.on_reason))

    def on_cmd(self, msg, a):
        with self.lock:
            self.cmds[a].append((rospy.get_time(), msg.linear.x, msg.angular.z))

    def on_pose(self, msg, a):
        with self.lock:
            self.poses[a].append((rospy.get_time(), msg.x, msg.y))

    def on_stop(self, msg):
        with self.lock:
            self.stops.append((rospy.get_time(), msg.data))

    def on_reason(self, msg):
        self.reason = msg.data

    def moving_after(self, t0, t1):
        """{agent: [(t, v, w)]} of the non-zero commands that came in (t0, t1]."""
        with self.lock:
            return {a: [c for c in cs if t0 < c[0] <= t1 and (c[1] or c[2])] for a, cs in self.cmds.items()
                    if any(t0 < c[0] <= t1 and (c[1] or c[2]) for c in cs)}

    def travel(self, t0, t1):
        """{agent: m it moved between its first and last pose in [t0, t1]}."""
        out = {}
        with self.lock:
            for a, ps in self.poses.items():
                inside = [p for p in ps if t0 <= p[0] <= t1]
                if len(inside) >= 2:
                    out[a] = math.hypot(inside[-1][1] - inside[0][1], inside[-1][2] - inside[0][2])
        return out

    def stopped_since(self):
        with self.lock:
            return next((t for t, on in reversed(self.stops) if on), None) if self.stops and self.stops[-1][1] else None


def sleep_sim(seconds, deadline):
    t0 = rospy.get_time()
    while rospy.get_time() - t0 < seconds and time.monotonic() < deadline and not rospy.is_shutdown():
        time.sleep(0.02)


class EmergencyStop(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.wall_limit = rospy.get_param('~wall_limit', 200.0)
        cls.deadline = time.monotonic() + cls.wall_limit
        st = StatusWatcher('/formation_stabilization/status').wait(wall_timeout=120.0)
        assert st is not None, 'no status of the formation node'
        cls.agents = list(st.agents)
        cls.watch = Watch(cls.agents)
        rospy.wait_for_service('/set_emergency_stop', timeout=60.0)
        cls.set_stop = rospy.ServiceProxy('/set_emergency_stop', SetBool)
        mode = str(rospy.get_param('~safety', 'robot')).lower()
        cls.mode = {'true': 'robot', '1': 'robot', '0': 'false'}.get(mode, mode)

    def wait_driving(self):
        """Until some turtle is commanded to move (the formation under way)."""
        while time.monotonic() < self.deadline:
            now = rospy.get_time()
            if self.watch.moving_after(now - 0.5, now):
                return
            time.sleep(0.05)
        self.fail('no turtle was commanded to move')

    def check_held(self, since, what):
        """Every command zero from ``since`` + BOUND on, and nobody moved, for HOLD s. With a
        filter after the controller, the test also asks turtle0's filter for 0.3 m/s all along
        (cmd_vel_wanted, as a controller that ignored the stop would): the last layer must hold."""
        stop_injecting = threading.Event()
        if self.mode != 'false':
            pub = rospy.Publisher('/%s/cmd_vel_wanted' % self.agents[0], Twist, queue_size=1)

            def inject():
                want = Twist()
                want.linear.x = 0.3
                while not stop_injecting.is_set() and not rospy.is_shutdown():
                    pub.publish(want)
                    time.sleep(0.01)
            threading.Thread(target=inject, daemon=True).start()
        try:
            sleep_sim(HOLD, self.deadline)
        finally:
            stop_injecting.set()
        now = rospy.get_time()
        late = self.watch.moving_after(since + BOUND, now)
        self.assertEqual(late, {}, '%s: non-zero commands later than %.3f s after the stop (agent: [(t, v, w)])'
                         % (what, BOUND))
        travel = self.watch.travel(since + BOUND + STEP, now)
        moved = {a: round(d, 4) for a, d in travel.items() if d > 1e-3}
        self.assertEqual(moved, {}, '%s: turtles moved while stopped (m)' % what)
        self.assertEqual(sorted(travel), sorted(self.agents), 'poses not seen from every turtle')
        last = {a: max((c[0] for c in cs if c[1] or c[2]), default=None) for a, cs in
                self.watch.moving_after(since - 1.0, now).items()}
        rospy.loginfo('estop_check: %s: last non-zero command after the stop: %s s' % (
            what, {a: round(t - since, 3) for a, t in last.items() if t is not None}))

    def test_1_asked_for_it_holds_every_robot_until_released(self):
        self.wait_driving()
        t_ask = rospy.get_time()
        r = self.set_stop(True)
        self.assertTrue(r.success, r.message)
        self.check_held(t_ask, 'asked for')
        self.assertIsNotNone(self.watch.stopped_since(), '/emergency_stop is not true')
        r = self.set_stop(False)
        self.assertTrue(r.success, r.message)
        wait_formation(self, 'square', max(10.0, self.deadline - time.monotonic()))

    def test_2_a_silent_localization_stops_every_robot(self):
        timeout = rospy.get_param('/emergency_stop/pose_timeout')
        r = rospy.ServiceProxy('/formation_stabilization/set_formation', SetFormation)(name='line', positions=[])
        self.assertTrue(r.success, r.message)
        self.wait_driving()
        one_process = rospy.get_param('~one_process', False)
        # one process: robot_nodes frozen (SIGSTOP), not killed: launch_agents' roslaunch would end
        # with its only node, and the test launch with it (required)
        killed = '/robot_nodes' if one_process else '/%s/pose_conv' % VICTIM
        pid = pid_of(killed)
        if one_process:
            self.addCleanup(os.kill, pid, signal.SIGCONT)
        os.kill(pid, signal.SIGSTOP if one_process else signal.SIGKILL)
        t_kill = rospy.get_time()
        while self.watch.stopped_since() is None and time.monotonic() < self.deadline:
            time.sleep(0.02)
        t_stop = self.watch.stopped_since()
        self.assertIsNotNone(t_stop, 'the emergency stop did not trip when %s went silent' % VICTIM)
        rospy.loginfo('estop_check: tripped %.3f s after %s was stopped (pose_timeout %.2f s): %s'
                      % (t_stop - t_kill, killed, timeout, self.watch.reason))
        # the last pose may have been up to a publish period before the kill
        # the last pose up to a step before the kill, the check's period, the hop to us, a loaded
        # machine (measured quiet: 1.02-1.04 s for a 1 s timeout)
        self.assertLessEqual(t_stop - t_kill, timeout + STEP + CHECK + PERIOD + LOAD, 'tripped late')
        self.assertGreater(t_stop - t_kill, timeout - PERIOD - STEP, 'tripped before the timeout')
        wait = time.monotonic() + 5.0     # ~reason is another topic: it may come a moment later
        while VICTIM not in self.watch.reason and time.monotonic() < wait:
            time.sleep(0.02)
        self.assertIn(VICTIM, self.watch.reason)
        if not one_process:
            self.check_held(t_stop, 'tripped')
        r = self.set_stop(False)
        self.assertFalse(r.success, 'released while %s is silent: %s' % (VICTIM, r.message))
        self.assertIn(VICTIM, r.message)


if __name__ == '__main__':
    rospy.init_node('estop_check')
    rostest.rosrun('formation_bringup', 'estop', EmergencyStop)
