#!/usr/bin/env python3
"""rostest client of first_turn_then_move_node with fake robot_pose and goal publishers."""
import math
import os
import signal
import subprocess
import threading
import time
import unittest

import rosgraph
import rospy
import rostest
from geometry_msgs.msg import PoseStamped, Twist
from rosgraph_msgs.msg import Clock, Log
from formation_common.processes import started

NODE = 'first_turn_then_move'


def pose_msg(x, y, yaw=0.0, frame='world', stamp=None):
    m = PoseStamped()
    m.header.frame_id = frame
    m.header.stamp = stamp if stamp is not None else rospy.Time.now()
    m.pose.position.x, m.pose.position.y = x, y
    m.pose.orientation.z, m.pose.orientation.w = math.sin(yaw / 2), math.cos(yaw / 2)
    return m


class Feeder(object):
    """Publishes the current pose and goal at 20 Hz (None = stop publishing that one)."""

    def __init__(self, ns=''):
        self.pose = None   # (x, y, yaw)
        self.goal = None   # (x, y)
        self.extra = []    # callables returning (publisher name, msg) sent each cycle too
        self.pose_pub = rospy.Publisher(ns + 'robot_pose', PoseStamped, queue_size=10)
        self.goal_pub = rospy.Publisher(ns + 'goal', PoseStamped, queue_size=10)
        self.cmds = []
        self.lock = threading.Lock()
        rospy.Subscriber(ns + 'cmd_vel', Twist, self._on_cmd)
        threading.Thread(target=self._run, daemon=True).start()

    def _on_cmd(self, msg):
        with self.lock:
            self.cmds.append((time.monotonic(), msg.linear.x, msg.angular.z))

    def _run(self):
        while not rospy.is_shutdown():
            if self.pose is not None:
                self.pose_pub.publish(pose_msg(*self.pose))
            if self.goal is not None:
                self.goal_pub.publish(pose_msg(*self.goal))
            for make in list(self.extra):
                which, msg = make()
                (self.pose_pub if which == 'pose' else self.goal_pub).publish(msg)
            time.sleep(0.05)

    def since(self, t0):
        with self.lock:
            return [c for c in self.cmds if c[0] >= t0]

    def wait_for(self, pred, timeout=15.0):
        """Wait (wall clock) for a command satisfying pred(v, w); return it or None."""
        t0 = time.monotonic()
        while time.monotonic() < t0 + timeout:
            for c in self.since(t0):
                if pred(c[1], c[2]):
                    return c
            time.sleep(0.02)
        return None


class FirstTurnThenMoveClientTest(unittest.TestCase):

    @classmethod
    def setUpClass(cls):
        cls.max_linear = rospy.get_param('~max_linear')
        cls.max_angular = rospy.get_param('~max_angular')
        cls.timeout = rospy.get_param('~timeout')
        cls.feed = Feeder()
        deadline = time.monotonic() + 10.0
        while not cls.feed.cmds and time.monotonic() < deadline:
            time.sleep(0.05)

    def setUp(self):
        self.feed.extra = []

    def assertCapped(self, cmds):
        for _, v, w in cmds:
            self.assertLessEqual(abs(v), self.max_linear + 1e-9)
            self.assertLessEqual(abs(w), self.max_angular + 1e-9)

    def drive_state(self):
        """Pose facing a far goal: the node must be driving."""
        self.feed.pose, self.feed.goal = (1.0, 1.0, math.pi / 2), (1.0, 9.0)
        self.assertIsNotNone(self.feed.wait_for(lambda v, w: v > 0.0), 'never drove')

    def test_0_zero_without_inputs(self):
        self.feed.pose = self.feed.goal = None
        time.sleep(self.timeout + 0.3)
        t0 = time.monotonic()
        time.sleep(0.5)
        cmds = self.feed.since(t0)
        self.assertGreaterEqual(len(cmds), 5, 'cmd_vel is not published at ~rate')
        self.assertTrue(all(v == 0.0 and w == 0.0 for _, v, w in cmds))
        self.feed.pose = (1.0, 1.0, 0.0)   # a pose alone is not enough
        time.sleep(0.5)
        self.assertTrue(all(v == 0.0 and w == 0.0 for _, v, w in self.feed.since(t0)))

    def test_1_turns_first_then_drives_within_caps(self):
        self.feed.pose, self.feed.goal = (1.0, 1.0, 0.0), (1.0, 9.0)   # goal 90 deg left
        t0 = time.monotonic()
        c = self.feed.wait_for(lambda v, w: w != 0.0)
        self.assertIsNotNone(c, 'never turned')
        self.assertEqual(c[1], 0.0, 'drove before facing the goal')
        self.assertAlmostEqual(c[2], self.max_angular)   # 4 * pi/2 saturates at the cap
        self.feed.pose = (1.0, 1.0, math.pi / 2)          # now facing it
        c = self.feed.wait_for(lambda v, w: v > 0.0)
        self.assertIsNotNone(c, 'never drove')
        self.assertAlmostEqual(c[1], self.max_linear)     # 8 m away: saturates at the cap
        self.assertCapped(self.feed.since(t0))
        # At the goal: stop.
        self.feed.pose = (1.0, 8.995, math.pi / 2)   # inside the default goal_tolerance (0.01 m)
        self.assertIsNotNone(self.feed.wait_for(lambda v, w: v == 0.0 and w == 0.0), 'no stop')

    def _check_stale(self, which):
        self.drive_state()
        setattr(self.feed, which, None)
        t0 = time.monotonic()
        # events, not a tight wall bound: the stop must come from the staleness rule (not before
        # ~timeout after the last message) and come at all; the upper bound is only for a node that
        # never stops (at 20 Hz it sees the staleness within 50 ms; 3 s leaves a loaded machine's
        # late ticks room: the old 0.5 s was a quiet machine's figure)
        c = self.feed.wait_for(lambda v, w: v == 0.0 and w == 0.0, timeout=self.timeout + 10.0)
        self.assertIsNotNone(c, 'kept driving with a stale %s' % which)
        self.assertGreater(c[0] - t0, self.timeout - 0.1, 'stopped before its %s was stale' % which)
        self.assertLess(c[0] - t0, self.timeout + 3.0)
        time.sleep(0.3)
        late = [x for x in self.feed.since(c[0])]
        self.assertTrue(late and all(v == 0.0 and w == 0.0 for _, v, w in late))
        self.drive_state()   # and it resumes once the data is fresh again

    def test_2_zero_when_goal_stale(self):
        self._check_stale('goal')

    def test_3_zero_when_pose_stale(self):
        self._check_stale('pose')

    def test_4_ignores_bad_frames_and_nan(self):
        self.drive_state()
        nan = float('nan')
        # Each of these, if accepted, would make the node turn (v = 0) or stop.
        self.feed.extra = [
            lambda: ('goal', pose_msg(1.0, -9.0, frame='map')),
            lambda: ('pose', pose_msg(1.0, 1.0, -math.pi / 2, frame='odom')),
            lambda: ('goal', pose_msg(nan, 5.0)),
            lambda: ('pose', pose_msg(1.0, nan, 0.0)),
            lambda: ('pose', pose_msg(1.0, 1.0, nan)),   # NaN quaternion
            lambda: ('goal', pose_msg(20.0, 1.0)),       # outside the workspace
        ]
        time.sleep(0.3)
        t0 = time.monotonic()
        time.sleep(1.5)
        cmds = self.feed.since(t0)
        self.feed.extra = []
        self.assertGreaterEqual(len(cmds), 20)
        self.assertTrue(all(v > 0.0 and abs(w) < 1e-6 for _, v, w in cmds),
                        'a bad message changed the command')
        master = rosgraph.Master('/test')
        self.assertTrue(master.lookupNode('/turtle1/' + NODE), 'node died')
        self.assertIsNotNone(self.feed.wait_for(lambda v, w: v > 0.0, timeout=15.0), 'stopped driving')

    def _run_node(self, ns, *args):
        env = dict(os.environ, PATH='/usr/bin:/bin:' + os.environ.get('PATH', ''))
        # stopped, with all it started, when the test ends (however it ends)
        return self.enterContext(started(['rosrun', 'first_turn_then_move', 'first_turn_then_move_node',
                                          '__ns:=' + ns, '_use_sim_time:=false'] + list(args), interrupt=False,
                                         stdout=subprocess.PIPE, stderr=subprocess.STDOUT, env=env,
                                         universal_newlines=True))

    def test_5_bad_params_are_fatal(self):
        for i, (arg, name) in enumerate((('_rate:=-5', '~rate'), ('_max_angular:=.nan', '~max_angular'),
                                         ('_goal_tolerance:=0', '~goal_tolerance'),
                                         ('_timeout:=fast', '~timeout'),
                                         ('_workspace:=[0, 0, 1]', '~workspace'))):
            p = self._run_node('/bad%d' % i, arg)
            try:
                out, _ = p.communicate(timeout=60.0)
            except subprocess.TimeoutExpired:
                self.fail('node with %s did not exit' % arg)
            self.assertNotEqual(p.returncode, 0, arg)
            self.assertIn(name, out, out)

    def test_6_zero_twist_on_shutdown(self):
        feed = Feeder('/shut/')
        p = self._run_node('/shut')
        try:
            feed.pose, feed.goal = (1.0, 1.0, 0.0), (9.0, 1.0)
            # wall-clock bounds of failures only: a node started on a loaded machine took over 10 s
            self.assertIsNotNone(feed.wait_for(lambda v, w: v > 0.0, timeout=60.0), 'never drove')
        finally:
            p.send_signal(signal.SIGINT)
            p.communicate(timeout=30.0)
        time.sleep(0.3)
        with feed.lock:
            last = feed.cmds[-1]
        self.assertEqual((last[1], last[2]), (0.0, 0.0), 'last command was not zero')

    def test_7_time_jump_backwards_drops_stored_data(self):
        # A second node under sim time, with /clock published here: the clock runs at 100 s,
        # then jumps back to 5 s as when a bag loops. Stored data stamped 100 s would look
        # "fresh" forever (negative age) unless the node drops it.
        clock_pub = rospy.Publisher('/clock', Clock, queue_size=10)
        sim = {'t': 100.0, 'run': True}
        pose_pub = rospy.Publisher('/jump/robot_pose', PoseStamped, queue_size=10)
        goal_pub = rospy.Publisher('/jump/goal', PoseStamped, queue_size=10)
        feed = Feeder('/jump/')
        feed.pose_pub.unregister()
        feed.goal_pub.unregister()
        publish = {'on': True}

        def run_clock():
            while sim['run'] and not rospy.is_shutdown():
                sim['t'] += 0.01
                stamp = rospy.Time.from_sec(sim['t'])
                clock_pub.publish(Clock(clock=stamp))
                if publish['on']:
                    pose_pub.publish(pose_msg(1.0, 1.0, 0.0, stamp=stamp))
                    goal_pub.publish(pose_msg(9.0, 1.0, stamp=stamp))
                time.sleep(0.01)

        rospy.set_param('/use_sim_time', True)
        threading.Thread(target=run_clock, daemon=True).start()
        p = self._run_node('/jump')
        try:
            # wall-clock bounds of failures only: a node started on a loaded machine took over 10 s
            self.assertIsNotNone(feed.wait_for(lambda v, w: v > 0.0, timeout=60.0), 'never drove')
            publish['on'] = False
            sim['t'] = 5.0
            t0 = time.monotonic()
            self.assertIsNotNone(feed.wait_for(lambda v, w: v == 0.0, timeout=10.0),
                                 'kept driving on data from before the time jump')
            time.sleep(0.5)
            after = [c for c in feed.since(t0)]
            self.assertTrue(after[-5:] and all(v == 0.0 for _, v, _w in after[-5:]))
            publish['on'] = True
            self.assertIsNotNone(feed.wait_for(lambda v, w: v > 0.0, timeout=15.0),
                                 'did not resume on fresh data')
        finally:
            sim['run'] = False
            rospy.set_param('/use_sim_time', False)
            p.send_signal(signal.SIGINT)
            try:
                p.communicate(timeout=30.0)
            except subprocess.TimeoutExpired:
                pass                          # the cleanup kills it

    def test_8_console_quiet_when_healthy_warns_on_a_stale_pose(self):
        # Start-up (inputs missing) is INFO once; a pose stale while its publisher is still
        # there is a WARN; a goal whose publisher left (its node stopped, as at shutdown) is
        # INFO, not a warning.
        logs, lock = [], threading.Lock()

        def on_log(m):
            if m.name == '/console/' + NODE:
                with lock:
                    logs.append((time.monotonic(), m.level, m.msg))
        rosout = rospy.Subscriber('/rosout', Log, on_log)
        feed = Feeder('/console/')
        p = self._run_node('/console', '_timeout:=0.5')

        def wait_log(pred, timeout):
            end = time.monotonic() + timeout
            while time.monotonic() < end:
                with lock:
                    hit = [x for x in logs if pred(x)]
                if hit:
                    return hit[0]
                time.sleep(0.05)
            return None
        try:
            # wall-clock bounds of failures only: a node started on a loaded machine took over 10 s
            self.assertIsNotNone(wait_log(lambda x: 'zero velocity until pose and goal arrive' in x[2], 60.0),
                                 'no start-up line')
            time.sleep(1.5)                      # still missing: said once only
            feed.pose, feed.goal = (1.0, 1.0, 0.0), (9.0, 1.0)
            self.assertIsNotNone(feed.wait_for(lambda v, w: v > 0.0, timeout=30.0), 'never drove')
            with lock:
                self.assertEqual([x[1] for x in logs if x[1] >= Log.WARN], [], 'a warning in a healthy start')
                self.assertEqual(len([x for x in logs if 'until pose and goal arrive' in x[2]]), 1)
                self.assertTrue(all(x[1] == Log.INFO for x in logs if 'arrive' in x[2]))
            feed.pose = None                     # the publisher stays, its poses stop
            t0 = time.monotonic()
            hit = wait_log(lambda x: x[0] > t0 and x[1] == Log.WARN and 'pose stale' in x[2], 15.0)
            self.assertIsNotNone(hit, 'a pose stale mid-run was not a warning')
            self.assertGreater(hit[0] - t0, 0.5 + 0.8, 'warned within the grace')   # timeout 0.5 s + grace 1 s
            feed.pose = (1.0, 1.0, 0.0)
            self.assertIsNotNone(feed.wait_for(lambda v, w: v > 0.0, timeout=15.0), 'did not resume')
            self.assertIsNotNone(wait_log(lambda x: x[0] > t0 and 'pose fresh again' in x[2], 15.0))
            feed.goal = None                     # now the goal's publisher leaves
            time.sleep(0.2)
            feed.goal_pub.unregister()
            t1 = time.monotonic()
            self.assertIsNotNone(wait_log(lambda x: x[0] > t1 and x[1] == Log.INFO and 'goal stopped' in x[2], 15.0),
                                 'a goal whose publisher left was not said')
            time.sleep(2.0)
            with lock:
                self.assertEqual([x[2] for x in logs if x[0] > t1 and x[1] >= Log.WARN], [],
                                 'a goal whose publisher left gave a warning')
        finally:
            rosout.unregister()
            p.send_signal(signal.SIGINT)
            try:
                p.communicate(timeout=30.0)
            except subprocess.TimeoutExpired:
                pass                          # the cleanup kills it


if __name__ == '__main__':
    rospy.init_node('first_turn_then_move_client')
    rostest.rosrun('first_turn_then_move', 'first_turn_then_move_client',
                   FirstTurnThenMoveClientTest)
