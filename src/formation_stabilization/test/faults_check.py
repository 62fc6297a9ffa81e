#!/usr/bin/env python3
"""rostest: the formation node ignores bad poses (non-finite, outside the workspace, wrong
frame, stamps going backwards) with a warning, clamps goals into the workspace, stops its goals
and names the agent when one goes silent, and resumes when it speaks again.

With ``~batch`` true (faults.test batch:=true) the same, every robot pose sent in one
formation_msgs/TeamPoses on /robot_poses (the node's ``~robot_poses``, robot_nodes' way), a
silent robot one missing from it, a bad or old pose one robot's entry."""
import math
import threading
import time
import unittest

import numpy as np
import rospy
import rostest
from formation_msgs.msg import TeamPoses
from geometry_msgs.msg import Pose2D, PoseStamped
from rosgraph_msgs.msg import Log

from formation_stabilization import algorithm
from formation_stabilization.config import WALL_MARGIN
from headless_turtlesim.kinematics import WORLD

AGENTS = ['turtle0', 'turtle1', 'turtle2', 'turtle3']
A = (np.ones((4, 4)) - np.eye(4)) / 3
SQUARE = np.array([[0, 0], [0, 3], [3, 3], [3, 0]], float)
START = np.array([[1.0, 2.0], [8.5, 1.5], [6.0, 9.0], [2.5, 7.0]])


class Faults(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.lock = threading.Lock()
        cls.positions = START.copy()
        cls.silent = set()
        cls.goals, cls.goal_times, cls.logs = {}, {}, []
        cls.goal_log = []                  # (wall time, agent, x, y) of every goal received
        for i, a in enumerate(AGENTS):
            rospy.Subscriber('/%s/goal' % a, PoseStamped, cls._on_goal, i)
        cls.levelled = []                  # (level, msg) of every /rosout message
        cls.rosout = rospy.Subscriber('/rosout', Log, lambda m: (cls.logs.append(m.msg), cls.levelled.append((m.level, m.msg))))
        cls.batch = rospy.get_param('~batch', False)
        if cls.batch:
            cls.pubs = [rospy.Publisher('/robot_poses', TeamPoses, queue_size=10)]
        else:
            cls.pubs = [rospy.Publisher('/%s/robot_pose' % a, PoseStamped, queue_size=10) for a in AGENTS]
        cls.timer = rospy.Timer(rospy.Duration(0.05), cls._publish)
        deadline = time.monotonic() + 10.0   # the node's log reaches us only once connected
        while cls.rosout.get_num_connections() == 0 and time.monotonic() < deadline:
            time.sleep(0.05)

    @classmethod
    def _on_goal(cls, msg, i):
        with cls.lock:
            cls.goals[i] = (msg.pose.position.x, msg.pose.position.y)
            cls.goal_times[i] = time.monotonic()
            cls.goal_log.append((cls.goal_times[i], i) + cls.goals[i])

    @classmethod
    def pose(cls, x, y, frame='world', stamp=None):
        m = PoseStamped()
        m.header.stamp = stamp or rospy.Time.now()
        m.header.frame_id = frame
        m.pose.position.x, m.pose.position.y = x, y
        m.pose.orientation.w = 1.0
        return m

    @classmethod
    def send(cls, poses, frame='world', stamp=None):
        """Robot poses {i: (x, y)} out: one robot_pose each, or all in one TeamPoses (~batch)."""
        stamp = stamp or rospy.Time.now()
        if not cls.batch:
            for i, (x, y) in poses.items():
                cls.pubs[i].publish(cls.pose(x, y, frame, stamp))
            return
        msg = TeamPoses()
        msg.header.stamp, msg.header.frame_id = rospy.Time.now(), frame
        for i, (x, y) in sorted(poses.items()):
            msg.names.append(AGENTS[i])
            msg.poses.append(Pose2D(x, y, 0.0))
            msg.stamps.append(stamp)
        cls.pubs[0].publish(msg)

    @classmethod
    def _publish(cls, _event):
        with cls.lock:
            pos, silent = cls.positions.copy(), set(cls.silent)
        cls.send({i: tuple(pos[i]) for i in range(len(AGENTS)) if AGENTS[i] not in silent})

    def change(self, positions=None, silent=None):
        """Changes what the publisher sends, and puts it back after the test whatever happens
        (a failed test must not leave the next ones with its positions or silent agents)."""
        def restore():
            with self.lock:
                Faults.positions, Faults.silent = START.copy(), set()
        self.addCleanup(restore)
        with self.lock:
            if positions is not None:
                Faults.positions = np.array(positions, float)
            if silent is not None:
                Faults.silent = set(silent)

    def expect(self):
        with self.lock:
            p = self.positions.copy()
        return algorithm.update(p, A, algorithm.b_matrix(A, SQUARE), 0.25)

    def wait_goals(self, expect, timeout=15.0):
        deadline = time.monotonic() + timeout
        worst = float('inf')
        while time.monotonic() < deadline:
            with self.lock:
                if len(self.goals) == 4:
                    worst = max(math.hypot(self.goals[i][0] - expect[i][0], self.goals[i][1] - expect[i][1])
                                for i in range(4))
            if worst < 1e-9:
                return worst
            time.sleep(0.05)
        return worst

    def wait_log(self, *words, timeout=15.0):
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if self.seen(*words):
                return True
            time.sleep(0.05)
        return False

    def seen(self, *words):
        return any(all(w in m for w in words) for m in list(self.logs))

    def test_1_bad_poses_are_ignored(self):
        """No goal computed from a bad pose is ever published: every goal from the first bad pose
        on is the one the good poses give. (Waiting until the goals are right again would not
        see it: the next good pose, 50 ms later, overwrites a bad one the node took.)"""
        self.assertLess(self.wait_goals(self.expect()), 1e-9)
        # each stamped as it is sent: one stamped 1 s before would make turtle0 silent (stale)
        bad = [(float('nan'), 1.0), (1.0, float('inf')), (20.0, 3.0), (-0.5, 3.0), (4.0, 4.0, 'map')]
        # turtle0's regular poses paused around each bad one: the node keeps only the newest
        # robot_pose (queue_size 1), and a good pose right behind a bad one could replace it
        # before its callback ran, or before a tick (10 Hz) used it. Alone for 0.3 s, the bad
        # pose meets 3 ticks; turtle0 silent that long is still under the stale_timeout (1 s).
        wanted = ['non-finite', 'outside the workspace', "frame 'map'"]
        start = time.monotonic()
        deadline = start + 15.0
        while time.monotonic() < deadline and not all(self.seen(w) for w in wanted):
            for b in bad:
                self.change(silent={'turtle0'})
                time.sleep(0.15)                    # no regular pose of turtle0 still on its way
                self.send({0: b[:2]}, *b[2:])
                time.sleep(0.3)
                with self.lock:
                    Faults.silent = set()
                time.sleep(0.2)
        self.assertLess(self.wait_goals(self.expect()), 1e-9)
        expect = self.expect()
        time.sleep(0.3)                             # the goals of the last ticks in too
        with self.lock:
            since = [(i, x, y) for t, i, x, y in self.goal_log if t >= start]
        self.assertGreater(len(since), 4)
        wrong = ['%s (%.3f, %.3f), not (%.3f, %.3f)' % (AGENTS[i], x, y, expect[i][0], expect[i][1])
                 for i, x, y in since if not math.hypot(x - expect[i][0], y - expect[i][1]) < 1e-9]
        self.assertFalse(wrong, 'goals computed from a bad pose were published (of %d since the first '
                         'bad pose): %s' % (len(since), '; '.join(wrong[:8])))
        for w in wanted:
            self.assertTrue(self.wait_log(w), w)

    def test_2_stamp_going_backwards_is_taken_with_a_warning(self):
        # turtle1's regular poses paused while the old-stamped one goes out: with queue_size 1 a
        # fresh pose right behind it could replace it before the node's callback ran
        self.assertLess(self.wait_goals(self.expect()), 1e-9)
        for _ in range(3):
            self.change(silent={'turtle1'})
            time.sleep(0.3)                     # no regular pose of turtle1 still on its way
            old = rospy.Time.now() - rospy.Duration(30.0)
            self.send({1: (8.5, 1.5)}, stamp=old)
            seen = self.wait_log('went backwards', timeout=5.0)
            with self.lock:
                Faults.silent = set()
            if seen:
                break
            time.sleep(0.5)                     # a fresh stamp in again before the next try
        self.assertTrue(seen, 'no warning about a robot_pose stamp going backwards')
        self.assertLess(self.wait_goals(self.expect()), 1e-9)

    def test_3_goals_are_clamped_into_the_workspace(self):
        self.change(positions=[[0.2, 0.2], [0.3, 0.4], [0.5, 0.3], [0.4, 0.2]])
        expect = self.expect()
        self.assertTrue((expect < 0).any(), 'the test positions should push a goal out')
        # into the workspace, WALL_MARGIN (0.45 m) inside each wall: a slot a filtered robot can hold
        self.assertLess(self.wait_goals(expect.clip(WALL_MARGIN, WORLD - WALL_MARGIN)), 1e-9)
        self.assertTrue(self.wait_log('outside the workspace', 'clamped'))

    def test_4_silent_agent_stops_goals_and_is_named(self):
        self.assertLess(self.wait_goals(self.expect()), 1e-9)
        self.change(silent={'turtle2'})
        time.sleep(1.0 + 1.0)   # stale_timeout 1 s, then some
        with self.lock:
            last = max(self.goal_times.values())
        time.sleep(0.5)
        with self.lock:
            self.assertEqual(max(self.goal_times.values()), last, 'goals still published with turtle2 silent')
        self.assertTrue(self.wait_log('turtle2', 'goals stopped'))
        self.assertIn(Log.WARN, [lv for lv, m in self.levelled if 'turtle2' in m and 'goals stopped' in m],
                      'a silent agent on a live connection is a WARN')
        with self.lock:
            Faults.silent = set()   # (and again by the cleanup, should an assertion above fail)
            self.goals.clear()
        t = time.monotonic()
        self.assertLess(self.wait_goals(self.expect()), 1e-9)
        with self.lock:
            self.assertGreater(min(self.goal_times.values()), t, 'goals did not resume')

    def test_5_stopped_node_is_info_not_warn(self):
        """An agent whose robot_pose publisher leaves (its node stopped, as at shutdown) stops the
        goals with an INFO naming it, not a WARN. Last: turtle3's publisher stays gone."""
        self.assertLess(self.wait_goals(self.expect()), 1e-9)
        del self.levelled[:]
        with self.lock:
            Faults.silent = {'turtle3'}
        self.pubs[-1].unregister()             # with ~batch: every robot's publisher
        self.assertTrue(self.wait_log('publisher gone', 'turtle3'))
        time.sleep(1.0)
        about = [(lv, m) for lv, m in self.levelled if 'turtle3' in m]
        self.assertIn(Log.INFO, [lv for lv, _ in about], about)
        self.assertNotIn(Log.WARN, [lv for lv, _ in about], about)


if __name__ == '__main__':
    rospy.init_node('formation_faults_check')
    rostest.rosrun('formation_stabilization', 'formation_faults', Faults)
