#!/usr/bin/env python3
"""rostest (agent.test): one formation_agent, fed robot poses and the active formation by this
test: its goal is algorithm.agent_update of its own and its one neighbour's pose (turtle2, not a
neighbour, makes no difference); when the neighbour goes silent the goals stop and the warning
names it; when it speaks again they resume; a formation without the agent's slot is ignored."""
import threading
import time
import unittest

import numpy as np
import rospy
import rostest
from geometry_msgs.msg import PoseStamped
from rosgraph_msgs.msg import Log

from formation_stabilization import algorithm
from formation_msgs.msg import ActiveFormation

SQUARE = np.array([[0, 0], [0, 3], [3, 3], [3, 0]], float)
AGENTS = ['turtle0', 'turtle1', 'turtle2', 'turtle3']


def pose(x, y):
    m = PoseStamped()
    m.header.stamp = rospy.Time.now()
    m.header.frame_id = 'world'
    m.pose.position.x, m.pose.position.y = x, y
    m.pose.orientation.w = 1.0
    return m


class Agent(unittest.TestCase):
    def setUp(self):
        self.lock = threading.Lock()
        self.goals, self.logs = [], []
        rospy.Subscriber('/turtle0/goal', PoseStamped, self._on_goal)
        rospy.Subscriber('/rosout', Log, lambda m: self.logs.append(m))
        self.form = rospy.Publisher('/formation_stabilization/active_formation', ActiveFormation,
                                    queue_size=1, latch=True)
        self.pubs = {a: rospy.Publisher('/%s/robot_pose' % a, PoseStamped, queue_size=1) for a in AGENTS[:3]}
        self.at = {'turtle0': (2.0, 2.0), 'turtle1': (6.0, 3.0), 'turtle2': (9.0, 9.0)}
        self.speaking = set(self.at)
        self.timer = rospy.Timer(rospy.Duration(0.05), self._publish)

    def tearDown(self):
        self.timer.shutdown()

    def _on_goal(self, msg):
        with self.lock:
            self.goals.append((time.monotonic(), msg.pose.position.x, msg.pose.position.y))

    def _publish(self, _):
        for a in list(self.speaking):
            self.pubs[a].publish(pose(*self.at[a]))

    def wait_goal(self, after, limit=30.0):
        deadline = time.monotonic() + limit
        while time.monotonic() < deadline:
            with self.lock:
                new = [g for g in self.goals if g[0] > after]
            if new:
                return new[-1]
            time.sleep(0.05)
        self.fail('no goal within %.0f s' % limit)

    def active(self, agents, z, theta=0.0, change=0):
        m = ActiveFormation(formation='square', theta=theta, agents=agents, change=change,
                            positions=[float(v) for v in np.asarray(z).reshape(-1)])
        m.header.frame_id = 'world'
        self.form.publish(m)

    def test_goal_silence_and_resume(self):
        self.active(AGENTS, SQUARE)
        g = self.wait_goal(time.monotonic())
        p0, p1 = np.array(self.at['turtle0']), np.array(self.at['turtle1'])
        want = algorithm.agent_update(p0, {'turtle1': p1 - p0}, {'turtle1': 1.0},
                                      algorithm.agent_b(SQUARE[0], {'turtle1': SQUARE[1]}, {'turtle1': 1.0}), 0.5)
        self.assertTrue(np.allclose(g[1:], want, atol=1e-9), '%s != %s' % (g[1:], want))
        # turtle2 is not a neighbour: moving it changes nothing
        self.at['turtle2'] = (1.0, 1.0)
        time.sleep(0.5)
        g = self.wait_goal(time.monotonic())
        self.assertTrue(np.allclose(g[1:], want, atol=1e-9))
        # the neighbour goes silent: goals stop (stale_timeout 1 s) and the warning names it
        self.speaking.discard('turtle1')
        silent_at = time.monotonic()
        deadline = silent_at + 30.0
        while True:
            with self.lock:
                last = self.goals[-1][0]
            if time.monotonic() - last > 2.0:
                break
            self.assertLess(time.monotonic(), deadline, 'goals did not stop')
            time.sleep(0.1)
        self.assertLess(last - silent_at, 10.0)
        deadline = time.monotonic() + 10.0
        while True:
            named = [m.msg for m in self.logs if m.level >= Log.WARN and m.name == '/turtle0/formation_agent'
                     and 'turtle1' in m.msg and 'stopped' in m.msg]
            if named or time.monotonic() > deadline:
                break
            time.sleep(0.1)
        self.assertTrue(named, 'no warning naming the silent neighbour turtle1 in %s' % [m.msg for m in self.logs])
        # it speaks again: goals resume, from its new position
        self.at['turtle1'] = (5.0, 5.0)
        self.speaking.add('turtle1')
        g = self.wait_goal(time.monotonic() + 0.3)
        p1 = np.array(self.at['turtle1'])
        want = algorithm.agent_update(p0, {'turtle1': p1 - p0}, {'turtle1': 1.0},
                                      algorithm.agent_b(SQUARE[0], {'turtle1': SQUARE[1]}, {'turtle1': 1.0}), 0.5)
        self.assertTrue(np.allclose(g[1:], want, atol=1e-9))
        # a formation without turtle1's slot is ignored: the goal stays the square's
        self.active(['turtle0', 'turtle2'], SQUARE[:2] * 5, change=1)
        time.sleep(1.0)
        g = self.wait_goal(time.monotonic())
        self.assertTrue(np.allclose(g[1:], want, atol=1e-9))
        # a rotation is followed
        self.active(AGENTS, SQUARE, theta=np.pi / 2, change=2)
        time.sleep(1.0)
        g = self.wait_goal(time.monotonic())
        want = algorithm.agent_update(p0, {'turtle1': p1 - p0}, {'turtle1': 1.0},
                                      algorithm.agent_b(SQUARE[0], {'turtle1': SQUARE[1]}, {'turtle1': 1.0}), 0.5,
                                      algorithm.rotation_2d(np.pi / 2))
        self.assertTrue(np.allclose(g[1:], want, atol=1e-9))


if __name__ == '__main__':
    rospy.init_node('agent_check')
    rostest.rosrun('formation_stabilization', 'agent', Agent)
