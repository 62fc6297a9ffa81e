#!/usr/bin/env python3
"""rostest (large_team.test): a team of fifty reaches its formation within a bound of simulated
time, as the formation node reports it (~reached_in) and as the simulator's own poses show it
afterwards (each turtle's pose read once: subscribing to fifty pose streams for the whole run
would slow the simulator it measures); no turtle outside the world."""
import time
import unittest

import numpy as np
import rospy
import rostest
from turtlesim.msg import Pose

from formation_stabilization import algorithm
from formation_stabilization.launching import WORLD

FS = '/formation_stabilization'


class LargeTeam(unittest.TestCase):
    def test_fifty_reach_the_formation(self):
        bound = rospy.get_param('~bound')
        deadline = time.monotonic() + rospy.get_param('~wall_limit')
        t0 = time.monotonic()
        while not rospy.has_param(FS + '/started_at'):
            self.assertLess(time.monotonic(), deadline, 'the formation node never had every pose')
            time.sleep(0.2)
        startup = time.monotonic() - t0
        agents = rospy.get_param(FS + '/agents')
        self.assertEqual(len(agents), 50)
        while not rospy.has_param(FS + '/reached_in'):
            self.assertLess(time.monotonic(), deadline, 'not reached within the wall-clock limit')
            self.assertLess(rospy.get_time() - rospy.get_param(FS + '/started_at'), bound,
                            'not reached within %.0f s simulated' % bound)
            time.sleep(0.2)
        reached_in = rospy.get_param(FS + '/reached_in')
        self.assertLess(reached_in, bound)
        z = np.array(rospy.get_param(FS + '/formations/' + rospy.get_param(FS + '/formation')), float)
        r = algorithm.rotation_2d(rospy.get_param(FS + '/theta', 0.0))
        poses = [rospy.wait_for_message('/%s/pose' % a, Pose, timeout=60) for a in agents]
        p = np.array([(m.x, m.y) for m in poses])
        self.assertTrue(((p > 0.0) & (p < WORLD)).all(), 'a turtle at a wall: %s' % p.tolist())
        err = algorithm.shape_error(p, z, r)
        self.assertLess(err, 1.5 * rospy.get_param(FS + '/reached_tolerance', 0.1),
                        'the simulator\'s poses are not in formation (shape error %.3f m)' % err)
        rospy.loginfo('50 turtles: started after %.0f s wall, formation reached in %.1f s simulated, '
                      'shape error %.3f m' % (startup, reached_in, err))


if __name__ == '__main__':
    rospy.init_node('large_team_check')
    rostest.rosrun('formation_stabilization', 'large_team_50', LargeTeam)
