#!/usr/bin/env python3
"""rostest: watching the simulator's own poses, the turtles reach the formation (shape error
under the tolerance, held 1 s) within a bound of simulated time, and never touch a wall."""
import time
import unittest

import numpy as np
import rospy
import rostest
from turtlesim.msg import Pose

from formation_stabilization import algorithm
from formation_stabilization.launching import WORLD


def wait_formation(case, name, wall_limit, bound=None):
    """Watches the simulator's poses until the turtles hold formation ``name`` (shape error under
    the tolerance for 1 s of ROS time); fails ``case`` past ``bound`` simulated seconds from the
    formation node's first update (~started_at: the time nodes take to start is not counted)
    or past the wall-clock limit. Returns (simulated seconds taken, turtles that touched a wall)."""
    fs = '/formation_stabilization'
    deadline = time.monotonic() + wall_limit
    while not rospy.has_param(fs + '/agents'):
        case.assertLess(time.monotonic(), deadline, 'no formation node parameters')
        time.sleep(0.1)
    agents = rospy.get_param(fs + '/agents')
    z = np.array(rospy.get_param(fs + '/formations/' + name), float)
    r = algorithm.rotation_2d(rospy.get_param(fs + '/theta', 0.0))
    tol = rospy.get_param(fs + '/reached_tolerance', 0.1)
    last, touched = {}, []

    def on_pose(msg, i):
        last[i] = (msg.x, msg.y)
        if not (0.0 < msg.x < WORLD and 0.0 < msg.y < WORLD):
            touched.append((agents[i], msg.x, msg.y))
    subs = [rospy.Subscriber('/%s/pose' % a, Pose, on_pose, i) for i, a in enumerate(agents)]
    t0 = below = None
    err = float('inf')
    try:
        while time.monotonic() < deadline:
            time.sleep(0.01)
            if len(last) < len(agents) or not rospy.has_param(fs + '/started_at'):
                continue
            now = rospy.get_time()
            if t0 is None or now < t0:          # the formation node's first update, or the clock restarted
                t0, below = min(now, rospy.get_param(fs + '/started_at')), None
            err = algorithm.shape_error(np.array([last[i] for i in range(len(agents))]), z, r)
            if err < tol:
                below = now if below is None else below
                if now - below >= 1.0:
                    rospy.loginfo('%s reached after %.1f s simulated (shape error %.3f m)' % (name, below - t0, err))
                    return below - t0, touched
            else:
                below = None
            if bound is not None:
                case.assertLess(now - t0, bound, 'not reached within %.0f s simulated (shape error %.3f)'
                                % (bound, err))
        case.fail('not reached within the wall-clock limit (shape error %.3f, poses from %d turtles)'
                  % (err, len(last)))
    finally:
        for s in subs:
            s.unregister()


class EndToEnd(unittest.TestCase):
    def test_formation_reached_inside_the_world(self):
        _, touched = wait_formation(self, rospy.get_param('~formation'), rospy.get_param('~wall_limit', 300.0),
                                    rospy.get_param('~bound'))
        self.assertEqual(touched, [], 'a turtle touched a wall')


if __name__ == '__main__':
    rospy.init_node('e2e_check')
    rostest.rosrun('formation_stabilization', 'e2e', EndToEnd)
