#!/usr/bin/env python3
"""rostest: /clock at the asked real-time factor, sim-time command timeout, ~spawn and ~random_spawn."""
import time
import unittest

import rospy
import rostest
from geometry_msgs.msg import Twist
from rosgraph_msgs.msg import Clock
from turtlesim.msg import Pose
from headless_turtlesim.kinematics import WORLD

W = WORLD
FACTOR = 10.0


class SimTime(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.wait_for_message('/clock', Clock, timeout=20)

    def test_clock_advances_at_the_factor(self):
        # never faster than asked (the simulator sleeps to its schedule: 10.0x on a quiet machine);
        # slower only as a loaded machine makes it, so the lower bound is a third of the factor
        # (a clock stuck at real time, or not scaled, fails both ways)
        t0w, t0 = time.monotonic(), rospy.get_time()
        time.sleep(3.0)
        rtf = (rospy.get_time() - t0) / (time.monotonic() - t0w)
        self.assertGreater(rtf, FACTOR / 3.0)
        self.assertLess(rtf, 1.2 * FACTOR)
        c = rospy.wait_for_message('/clock', Clock, timeout=20).clock
        self.assertEqual(c.to_nsec() % 16000000, 0)    # whole 16 ms steps

    def test_the_clock_loopback_is_dropped_only_with_the_internals(self):
        # the internal path unsubscribes the simulator from its own /clock; the public one keeps it
        import rosgraph
        _, subs, _ = rosgraph.Master('/test_sim_time').getSystemState()
        clock_subs = dict((t, n) for t, n in subs).get('/clock', [])
        public = rospy.get_param('~public_api', False)
        self.assertEqual('/turtlesim' in clock_subs, public, clock_subs)

    def test_start_up_turtles(self):
        p = rospy.wait_for_message('/leader/pose', Pose, timeout=20)
        self.assertAlmostEqual(p.x, 1.0, places=5)
        self.assertAlmostEqual(p.y, 2.0, places=5)
        self.assertAlmostEqual(p.theta, 0.5, places=6)
        for k in range(3):
            p = rospy.wait_for_message('/turtle%d/pose' % k, Pose, timeout=20)
            self.assertTrue(1.0 <= p.x <= W - 1.0 and 1.0 <= p.y <= W - 1.0)
        topics = [t for t, _ in rospy.get_published_topics()]
        self.assertNotIn('/turtle3/pose', topics)

    def test_timeout_counts_simulated_time(self):
        seen = []
        sub = rospy.Subscriber('/turtle0/pose', Pose,
                               lambda m: seen.append((time.monotonic(), rospy.get_time(), m.linear_velocity)))
        pub = rospy.Publisher('/turtle0/cmd_vel', Twist, queue_size=1)
        deadline = time.monotonic() + 5
        while pub.get_num_connections() == 0 and time.monotonic() < deadline:
            time.sleep(0.01)
        time.sleep(0.2)
        tw = Twist()
        tw.linear.x = 0.5
        pub.publish(tw)
        # by events: until a pose at rest follows the motion (1 s simulated, 0.1 s wall at 10x)
        deadline = time.monotonic() + 20.0
        while time.monotonic() < deadline and not (any(v > 0 for _, _, v in seen) and seen[-1][2] == 0.0):
            time.sleep(0.02)
        sub.unregister()
        moving = [(w, s) for w, s, v in seen if v > 0]
        self.assertTrue(moving, 'the command never moved the turtle')
        self.assertEqual(seen[-1][2], 0.0, 'the turtle did not stop')
        sim = moving[-1][1] - moving[0][1]
        # the timeout counts simulated seconds: a wall-clock 1 s would be 10 simulated here
        self.assertGreater(sim, 0.7)
        self.assertLess(sim, 1.3)


if __name__ == '__main__':
    rospy.init_node('test_sim_time')
    rostest.rosrun('headless_turtlesim', 'sim_time', SimTime)
