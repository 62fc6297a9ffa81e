#!/usr/bin/env python3
"""rostest of distributed mode (distributed.test): no central formation node runs; each
formation_agent subscribes to exactly its own and its neighbours' robot_pose, as the master's
system state lists them; an agent killed with SIGKILL is respawned and rejoins (the formation is
reached, then a rotation of it, which the respawned agent must take from the latched topic)."""
import math
import os
import sys
import time
import unittest

import numpy as np
import rosgraph
import rospy
import rostest
import yaml
from std_msgs.msg import Float64

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from e2e_check import wait_formation  # noqa: E402
from respawn_check import kill_and_await_respawn  # noqa: E402
from formation_msgs.srv import SetRotation  # noqa: E402

FS = '/formation_stabilization'
# topics every agent subscribes to besides robot poses: the coordinator's formation and pause, sim time
COMMON = {FS + '/active_formation', FS + '/paused', '/clock'}
VICTIM = 'turtle2'      # senses turtle0 and turtle3


def system_state():
    """(publishers, subscribers) {topic: set of nodes}, once every agent's formation_agent has
    subscribed to all it will (its subscriptions are made before its first tick)."""
    master = rosgraph.Master('/distributed_check')
    pubs, subs, _ = master.getSystemState()
    return ({t: set(n) for t, n in pubs}, {t: set(n) for t, n in subs})


class Distributed(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        with open(rospy.get_param('~config')) as f:
            cfg = yaml.safe_load(f)
        cls.agents = cfg['agents']
        cls.adjacency = np.array(cfg['adjacency'], float)
        deadline = time.monotonic() + 180.0
        want = {'/%s/formation_agent' % a for a in cls.agents}
        while True:   # every agent up (a loaded machine starts 40 nodes slowly)
            pubs, _ = system_state()
            up = {n for t, nodes in pubs.items() if t.endswith('/goal') for n in nodes}
            if want <= up:
                break
            assert time.monotonic() < deadline, 'agents not up: %s' % sorted(want - up)
            time.sleep(0.5)

    def test_1_subscriptions_are_exactly_the_neighbours(self):
        deadline = time.monotonic() + 60.0
        while True:
            pubs, subs = system_state()
            wrong = {}
            for i, a in enumerate(self.agents):
                node = '/%s/formation_agent' % a
                got = {t for t, nodes in subs.items() if node in nodes}
                want = {'/%s/robot_pose' % a} | COMMON | {'/%s/robot_pose' % self.agents[j]
                                                          for j in np.flatnonzero(self.adjacency[i] > 0)}
                published = {t for t, nodes in pubs.items() if node in nodes}
                if got != want or published != {'/%s/goal' % a, '/rosout'}:
                    wrong[a] = (sorted(got ^ want), sorted(published))
            if not wrong or time.monotonic() > deadline:
                break
            time.sleep(1.0)
        self.assertEqual(wrong, {}, 'subscriptions that differ from the neighbours (symmetric '
                         'difference) and publications, per agent')
        # no central formation node: nobody but the agents publishes goals
        goal_publishers = {n for t, nodes in pubs.items() if t.endswith('/goal') for n in nodes}
        self.assertEqual(goal_publishers, {'/%s/formation_agent' % a for a in self.agents})
        self.assertNotIn(FS, {n for t, nodes in pubs.items() if t.endswith('/goal') for n in nodes})

    def test_2_killed_agent_rejoins(self):
        wait_formation(self, 'octagon', 240.0)
        kill_and_await_respawn(self, '/%s/formation_agent' % VICTIM, 60.0)
        # The respawned agent publishes goals again (it found the formation on the latched topic).
        goals = []
        sub = rospy.Subscriber('/%s/goal' % VICTIM, rospy.AnyMsg, lambda m: goals.append(time.monotonic()))
        respawned = time.monotonic()
        while not [t for t in goals if t > respawned]:
            self.assertLess(time.monotonic(), respawned + 60.0, 'the respawned agent publishes no goal')
            time.sleep(0.1)
        sub.unregister()
        rotate = rospy.ServiceProxy(FS + '/set_rotation', SetRotation)
        rotate.wait_for_service(timeout=30.0)
        self.assertTrue(rotate(theta=math.pi / 8).success)
        wait_formation(self, 'octagon', 240.0)
        err = rospy.wait_for_message(FS + '/shape_error', Float64, timeout=30.0).data
        self.assertLess(err, 0.2)


if __name__ == '__main__':
    rospy.init_node('distributed_check')
    rostest.rosrun('formation_bringup', 'distributed', Distributed)
