#!/usr/bin/env python3
"""rostest of ~undriven_real_time_factor (undriven.test, 1x): turtle1 without a command holds
the simulator at real time; driven, it runs as fast as the driver allows; a second turtle
spawned without a command holds it at real time again, and killed it does not."""
import threading
import time
import unittest

import rospy
import rostest
from geometry_msgs.msg import Twist
from rosgraph_msgs.msg import Clock
from turtlesim.srv import Kill, Spawn

from test_pacing import wait_connected

SLOW = (0.6, 1.4)   # real time, within what a loaded machine's sleeps give
FAST = 1.6          # paced by one 20 Hz rospy driver: tens of x on a quiet machine, 5x and more loaded


def speed(seconds=1.5):
    """Simulated seconds per wall second, over ``seconds`` of wall time."""
    t0w, t0 = time.monotonic(), rospy.get_time()
    time.sleep(seconds)
    return (rospy.get_time() - t0) / (time.monotonic() - t0w)


class Undriven(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.wait_for_message('/clock', Clock, timeout=30)
        rospy.wait_for_service('/spawn', timeout=30)

    def test_undriven_turtles_hold_the_simulator_at_real_time(self):
        rtf = speed()
        self.assertTrue(SLOW[0] < rtf < SLOW[1], 'turtle1 has had no cmd_vel: %.2fx, not about 1x' % rtf)
        pub = rospy.Publisher('/turtle1/cmd_vel', Twist, queue_size=1)
        self.assertTrue(wait_connected(pub))
        stop = threading.Event()

        def drive():                       # a controller: 20 Hz of ROS time
            rate = rospy.Rate(20.0)
            while not stop.is_set() and not rospy.is_shutdown():
                pub.publish(Twist())
                rate.sleep()
        driver = threading.Thread(target=drive, daemon=True)
        driver.start()
        try:
            time.sleep(0.5)
            rtf = speed()
            self.assertGreater(rtf, FAST, 'every turtle driven, yet %.2fx' % rtf)
            rospy.ServiceProxy('/spawn', Spawn)(2.0, 2.0, 0.0, 'idle')     # no command for it
            rtf = speed()
            self.assertTrue(SLOW[0] < rtf < SLOW[1], 'a turtle with no cmd_vel spawned: %.2fx, not about 1x' % rtf)
            rospy.ServiceProxy('/kill', Kill)('idle')
            time.sleep(0.3)
            rtf = speed()
            self.assertGreater(rtf, FAST, 'the undriven turtle killed, yet %.2fx' % rtf)
        finally:
            stop.set()
            driver.join(2.0)


if __name__ == '__main__':
    rospy.init_node('test_undriven')
    rostest.rosrun('headless_turtlesim', 'undriven', Undriven)
