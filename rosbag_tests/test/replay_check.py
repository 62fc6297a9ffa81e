#!/usr/bin/env python3
"""rostest: replaying a series bag into a live formation node, every goal it publishes is
equation (1) on the replayed poses (to 1e-6), and for the same input poses equals the goal the
bag recorded. The bag is played twice: the second replay gives the same goals for the same
input poses. The scenario's service calls, replayed as events, are re-enacted on the node."""
import json
import subprocess
import time
import unittest
from collections import defaultdict

import numpy as np
import rospy
import rostest
from geometry_msgs.msg import PoseStamped
from std_msgs.msg import String

from formation_stabilization import algorithm
from formation_stabilization.srv import SetFormation, SetRotation
from rosbag_tests.bags import SeriesBag
from rosbag_tests.inverse import affine_form, explain, implied_positions

FS = '/formation_stabilization'
TOL = 1e-6


class Replay(unittest.TestCase):
    def setUp(self):
        self.bag = SeriesBag(rospy.get_param('~bag'))
        self.agents = self.bag.agents
        self.live = defaultdict(dict)              # (replay, stamp ns) -> {agent index: (x, y)}
        self.replay = 0
        self.sent = defaultdict(list)              # agent index -> replayed (x, y)
        for i, a in enumerate(self.agents):
            rospy.Subscriber('/%s/goal' % a, PoseStamped, self._on_goal, i, queue_size=100)
            rospy.Subscriber('/%s/robot_pose' % a, PoseStamped, self._on_pose, i, queue_size=100)
        rospy.Subscriber('/scenario/events', String, self._on_event, queue_size=10)
        rospy.wait_for_service(FS + '/set_formation', timeout=30)
        self.services = {FS + '/set_formation': rospy.ServiceProxy(FS + '/set_formation', SetFormation),
                         FS + '/set_rotation': rospy.ServiceProxy(FS + '/set_rotation', SetRotation)}
        self.reenacted = []
        self.cands = self.candidates()

    def _on_goal(self, msg, i):
        self.live[(self.replay, msg.header.stamp.to_nsec())][i] = (msg.pose.position.x, msg.pose.position.y)

    def _on_pose(self, msg, i):
        self.sent[i].append((msg.pose.position.x, msg.pose.position.y))

    def _on_event(self, msg):
        ev = json.loads(msg.data)
        action = ev.get('action')
        if ev.get('kind') == 'start' and ev.get('step') == 1:   # a replay starts: the recording's start state
            p = self.bag.params
            self.services[FS + '/set_formation'](name=p['formation'], positions=[])
            self.services[FS + '/set_rotation'](theta=float(p.get('theta', 0.0)))
        if ev.get('kind') == 'start' and action and action['service'] in self.services:
            r = self.services[action['service']](**action['request'])
            self.reenacted.append((action['service'], r.success))

    def candidates(self):
        """(M, c, label) of every formation/rotation the series went through."""
        p = self.bag.params
        a = np.array(p['adjacency'], float)
        h = float(p.get('h', 0.25))
        name, theta = p['formation'], float(p.get('theta', 0.0))
        states = [(name, theta)]
        for ev in self.bag.events:
            act = ev.get('action')
            if ev.get('kind') != 'start' or not act:
                continue
            if act['service'].endswith('set_formation'):
                name = act['request']['name']
            elif act['service'].endswith('set_rotation'):
                theta = float(act['request']['theta'])
            states.append((name, theta))
        out = []
        for name, theta in dict.fromkeys(states):   # each state once, in order
            m, c = affine_form(a, np.array(p['formations'][name], float), h, algorithm.rotation_2d(theta))
            out.append((m, c, '%s@%.3f' % (name, theta)))
        return out

    def test_replayed_goals_are_equation_1(self):
        topics = ['/%s/robot_pose' % a for a in self.agents] + ['/scenario/events']
        time.sleep(1.0)  # let the subscriptions connect before the first message
        runs = []
        for replay in (1, 2):
            self.replay = replay
            play = subprocess.run(['rosbag', 'play', '--clock', '-q', '-r', str(rospy.get_param('~rate', 4.0)),
                                   self.bag.path, '--topics'] + topics, timeout=150)
            self.assertEqual(play.returncode, 0)
            time.sleep(1.0)
            runs.append(self._check_run(replay))
        self._regression(runs[0], self.recorded(), 'the recording')
        self._regression(runs[1], {k: g for k, g in self.keyed(runs[0])}, 'the first replay')

    def _check_run(self, replay):
        n = len(self.agents)
        ticks = [(ns, np.array([g[i] for i in range(n)])) for (r, ns), g in sorted(self.live.items())
                 if r == replay and len(g) == n]
        self.assertGreater(len(ticks), 50, 'the live node published too few goals')
        self.assertEqual([ok for _, ok in self.reenacted], [True] * len(self.reenacted))
        # what rosbag play sends is the bag's robot_pose messages: compare with all of them (a
        # subscriber of this checker may drop one under load that the node did receive)
        sent = {i: np.array([r[1:3] for r in self.bag.robot_poses[a]]) for i, a in enumerate(self.agents)}
        self.assertTrue(all(len(self.sent[i]) for i in range(len(self.agents))), 'no replayed robot_pose arrived')
        bad = []
        for ns, goals in ticks:
            label, worst = explain(goals, self.cands, sent, TOL)
            if label is None:
                bad.append((ns * 1e-9, worst))
        self.assertEqual(bad[:5], [], 'replay %d: %d of %d goal updates are not equation (1) on replayed poses '
                         '(time, distance of the implied input to the nearest replayed pose)'
                         % (replay, len(bad), len(ticks)))
        return ticks

    def keyed(self, ticks):
        """(candidate label, implied input rounded) -> goals, for every update and candidate."""
        for _, goals in ticks:
            for m, c, label in self.cands:
                p = implied_positions(goals, m, c)
                if p is not None:
                    yield (label, tuple(np.round(p, 7).ravel())), goals

    def recorded(self):
        out = {}
        for key, goals in self.keyed(self.bag.goal_ticks):
            out.setdefault(key, goals)
        return out

    def _regression(self, ticks, reference, what):
        """Where the live node saw the same input poses as ``reference``, the same goals."""
        matched = 0
        for tick in ticks:
            for key, goals in self.keyed([tick]):
                ref = reference.get(key)
                if ref is not None:
                    matched += 1
                    worst = float(np.max(np.hypot(*(ref - goals).T)))
                    self.assertLess(worst, TOL, 'goal differs from %s by %.3g m' % (what, worst))
                    break
        rospy.loginfo('replay: %d live updates, %d with the same input as %s' % (len(ticks), matched, what))
        self.assertGreater(matched, 0, 'no live update saw the same input poses as %s' % what)


if __name__ == '__main__':
    rospy.init_node('replay_check')
    rostest.rosrun('rosbag_tests', 'replay', Replay)
