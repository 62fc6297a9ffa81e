#!/usr/bin/env python3
"""rostest (large_team.test): a team of fifty reaches its formation within a bound of simulated
time, as the formation node reports it (~status) and as the simulator's own poses show it
afterwards (each turtle's pose read once: subscribing to fifty pose streams for the whole run
would slow the simulator it measures); no turtle outside the world."""
import time
import unittest

import numpy as np
import rospy
import rostest
from turtlesim.msg import Pose

from formation_stabilization import algorithm
from headless_turtlesim.kinematics import WORLD
from formation_common.status import StatusWatcher, positions, started

FS = '/formation_stabilization'


class LargeTeam(unittest.TestCase):
    def test_fifty_reach_the_formation(self):
        bound = rospy.get_param('~bound')
        wall_limit = rospy.get_param('~wall_limit')
        t0 = time.monotonic()
        watcher = StatusWatcher(FS + '/status')
        st = watcher.wait(started, wall_timeout=wall_limit)
        self.assertIsNotNone(st, 'the formation node never had every pose')
        startup = time.monotonic() - t0
        agents = list(st.agents)
        self.assertEqual(len(agents), 50)
        t_started = st.started.to_sec()
        st = watcher.wait(lambda s: s.reached or rospy.get_time() - t_started > bound,
                          wall_timeout=max(0.0, wall_limit - startup))
        self.assertIsNotNone(st, 'not reached within the wall-clock limit')
        self.assertTrue(st.reached, 'not reached within %.0f s simulated' % bound)
        reached_in = st.reached_in
        self.assertLess(reached_in, bound)
        watcher.close()
        z = np.array(positions(st), float)
        r = algorithm.rotation_2d(st.theta)
        poses = [rospy.wait_for_message('/%s/pose' % a, Pose, timeout=60) for a in agents]
        p = np.array([(m.x, m.y) for m in poses])
        self.assertTrue(((p > 0.0) & (p < WORLD)).all(), 'a turtle at a wall: %s' % p.tolist())
        err = algorithm.shape_error(p, z, r)
        self.assertLess(err, 0.15,
                        'the simulator\'s poses are not in formation (shape error %.3f m)' % err)
        rospy.loginfo('50 turtles: started after %.0f s wall, formation reached in %.1f s simulated, '
                      'shape error %.3f m' % (startup, reached_in, err))


if __name__ == '__main__':
    rospy.init_node('large_team_check')
    rostest.rosrun('formation_bringup', 'large_team_50', LargeTeam)
