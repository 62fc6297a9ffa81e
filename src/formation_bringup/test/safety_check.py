#!/usr/bin/env python3
"""rostest: turtles on a collision course keep the safety distance (closest approach of two
centres, from the simulator's own poses) and still reach their formation.

Modes (~mode): ``switch`` waits for the config's formation, switches to ~switch_to and waits for
that (head-on pair, eight-turtle swap); ``scenario`` waits for a series' PASS summary."""
import itertools
import math
import threading
import time
import unittest

import rospy
import rostest
from std_msgs.msg import Float64
from turtlesim.msg import Pose

from e2e_check import wait_formation
from formation_msgs.srv import SetFormation
from formation_common.status import StatusWatcher, wait_summary

FS = 'formation_stabilization'


class Closest:
    """Closest approach of any two turtles' centres seen so far."""

    def __init__(self, agents):
        self.lock = threading.Lock()
        self.last = {}
        self.closest = (math.inf, None)
        self.subs = [rospy.Subscriber('/%s/pose' % a, Pose, self.on_pose, a) for a in agents]

    def on_pose(self, msg, name):
        with self.lock:
            self.last[name] = (msg.x, msg.y)
            for (a, p), (b, q) in itertools.combinations(self.last.items(), 2):
                d = math.hypot(p[0] - q[0], p[1] - q[1])
                if d < self.closest[0]:
                    self.closest = (d, (a, b))


class Safety(unittest.TestCase):
    def test_safety_distance_kept_and_formation_reached(self):
        wall_limit = rospy.get_param('~wall_limit', 200.0)
        deadline = time.monotonic() + wall_limit
        st = StatusWatcher(FS + '/status').wait(wall_timeout=wall_limit)
        self.assertIsNotNone(st, 'no status of the formation node')
        closest = Closest(st.agents)
        reported = []
        mode = str(rospy.get_param('~safety', 'robot')).lower()
        mode = {'true': 'robot', '1': 'robot', '0': 'false'}.get(mode, mode)
        # what the filters report: the central one the closest pair, each robot's its nearest neighbour
        topics = {'central': ['/safety_filter/closest_approach'],
                  'robot': ['/%s/safety_filter/closest' % a for a in st.agents]}.get(mode, [])
        for topic in topics:
            rospy.Subscriber(topic, Float64, lambda m: reported.append(m.data))
        if rospy.get_param('~mode') == 'switch':
            wait_formation(self, st.formation, wall_limit)
            before = closest.closest[0]
            rospy.wait_for_service(FS + '/set_formation', timeout=30)
            r = rospy.ServiceProxy(FS + '/set_formation', SetFormation)(name=rospy.get_param('~switch_to'), positions=[])
            self.assertTrue(r.success, r.message)
            switched = rospy.get_time()
            wait_formation(self, rospy.get_param('~switch_to'), max(10.0, deadline - time.monotonic()))
            took = rospy.get_time() - switched
            rospy.loginfo('safety_check: %s reached %.1f s simulated after the switch; closest approach %.3f m '
                          '(%.3f m before the switch) %s' % (rospy.get_param('~switch_to'), took, closest.closest[0],
                                                             before, closest.closest[1]))
            self.assertLess(took, rospy.get_param('~bound'), 'the switch took too long')
        else:
            summary, last = wait_summary(max(0.0, deadline - time.monotonic()))
            self.assertIsNotNone(summary, 'no summary within the wall-clock limit; last event: %s' % last)
            self.assertTrue(summary.ok, summary.what)
            rospy.loginfo('safety_check: series passed; closest approach %.3f m %s' % closest.closest)
        distance = rospy.get_param('~distance')
        self.assertIsNotNone(closest.closest[1], 'no two turtles\' poses seen')
        self.assertGreaterEqual(closest.closest[0], distance, 'turtles %s came %.3f m close (< %.2f m)'
                                % (closest.closest[1], closest.closest[0], distance))
        if topics:
            self.assertTrue(reported, 'none of %s published (safety:=%s)' % (', '.join(topics), mode))


if __name__ == '__main__':
    rospy.init_node('safety_check')
    rostest.rosrun('formation_bringup', 'safety', Safety)
