#!/usr/bin/env python3
"""rostest of ~pace (pacing.test): at real_time_factor 0 with ~pace 0.05 the simulator never
takes more than 5 steps (0.080 s) on one command of a 20 Hz driver (4 past the step it came at); past a driver that goes
silent it creeps (a step per 0.25 s wall) until ~pace_timeout (3 s wall here), then runs free;
it does not wait at all for one that disconnects."""
import threading
import time
import unittest
import xmlrpc.client

import rosgraph
import rospy
import rostest
from geometry_msgs.msg import Twist
from rosgraph_msgs.msg import Clock
from turtlesim.msg import Pose

LEAD = 4          # ceil(0.05 / 0.016)
TIMEOUT = 3.0     # ~pace_timeout of pacing.test
# Running free against waiting: waiting, the simulator creeps a step per 0.25 s wall (0.064x real
# time); free, one turtle runs at hundreds of x on a quiet machine, and fell under 5x beside three
# other test suites on two cores (make test-fresh, 2026-12-17). 1x tells the two apart with
# margin on either side, on any load.
FREE = 1.0


def new_driver(timeout=10.0):
    """A publisher on /turtle1/cmd_vel, once the simulator holds no connection to the previous
    test's (unregistered just before). rospy ignores a new publisher at an address it still has
    a connection to, so a new one announced before the simulator has dropped the old connection
    is never connected (seen in make test: 20 s without a connection in test_4)."""
    topic = '/turtle1/cmd_vel'
    master = rosgraph.Master(rospy.get_name())
    sim = xmlrpc.client.ServerProxy(master.lookupNode('/turtlesim'))
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        code, _, info = sim.getBusInfo(rospy.get_name())
        if code != 1 or not [c for c in info if len(c) > 4 and c[4] == topic]:
            break
        time.sleep(0.05)
    return rospy.Publisher(topic, Twist, queue_size=1)


def wait_connected(pub, n=1, timeout=20.0):
    deadline = time.monotonic() + timeout
    while pub.get_num_connections() < n and time.monotonic() < deadline:
        time.sleep(0.01)
    return pub.get_num_connections() >= n


class Pacing(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.wait_for_message('/clock', Clock, timeout=30)

    def test_1_runs_free_without_a_driver(self):
        t0w, t0 = time.monotonic(), rospy.get_time()
        time.sleep(1.0)
        rtf = (rospy.get_time() - t0) / (time.monotonic() - t0w)
        self.assertGreater(rtf, FREE, 'nothing drives the turtle: the simulator must not wait')

    def test_2_a_rate_driver_is_kept_pace_with(self):
        counts = {}
        lock = threading.Lock()

        def on_pose(m):
            with lock:
                k = round(m.angular_velocity * 1000)
                counts[k] = counts.get(k, 0) + 1
        sub = rospy.Subscriber('/turtle1/pose', Pose, on_pose)
        pub = new_driver()
        self.assertTrue(wait_connected(pub))
        # the poses must be coming in before the first command: make test once saw the
        # commands 1-39 applied before this subscription's connection came up
        deadline = time.monotonic() + 20.0
        while time.monotonic() < deadline:
            with lock:
                if counts:
                    break
            time.sleep(0.01)
        self.assertTrue(counts, 'no pose of turtle1 within 20 s')
        time.sleep(0.5)
        rate = rospy.Rate(20.0)            # ROS time, as a controller
        t0w, t0 = time.monotonic(), rospy.get_time()
        for k in range(1, 121):
            tw = Twist()
            tw.angular.z = k * 0.001       # the step that applies command k shows k in the pose
            pub.publish(tw)
            rate.sleep()
        rtf = (rospy.get_time() - t0) / (time.monotonic() - t0w)
        pub.unregister()
        time.sleep(0.5)
        sub.unregister()
        with lock:
            seen = {k: c for k, c in counts.items() if 1 <= k < 120}
        # a few come two in one step (the driver's Rate catching up) and the second replaces the first
        self.assertGreater(len(seen), 80, 'too few commands reached the simulator: %s' % sorted(seen))
        # each command is applied for the steps until the next one arrives: with pacing at most
        # LEAD + 1 (5) steps (the simulator may go LEAD steps past the step at which a command
        # came, and one that came before that step read its inputs acts from that step on: the
        # pacer must let a driver whose next tick is 4 steps away reach it), unless the driver
        # was more than 0.25 s (wall) late, when the simulator creeps on a step at a time (a
        # loaded machine); without pacing, as many steps as the simulator makes in the
        # driver's 50 ms: tens
        longer = sorted(c for c in seen.values() if c > LEAD + 1)
        self.assertLessEqual(len(longer), 0.1 * len(seen), 'commands lasted %s steps: %s' % (longer, seen))
        rospy.loginfo('paced 20 Hz driver: %.1fx real time, steps per command %s' % (
            rtf, sorted(set(seen.values()))))

    def test_3_a_silent_driver_is_crept_past_then_released(self):
        pub = new_driver()
        self.assertTrue(wait_connected(pub))
        pub.publish(Twist())
        time.sleep(0.3)                    # the command is in, the simulator stops 4 steps on
        t0w, t0 = time.monotonic(), rospy.get_time()
        time.sleep(1.0)                    # well within ~pace_timeout (3 s)
        crept = (rospy.get_time() - t0) / (time.monotonic() - t0w)
        # one step per 0.25 s of waiting: 0.064x real time at most (it ran at > FREE when free;
        # with the 20 ms it had before, 0.8x)
        self.assertLess(crept, 0.3, 'it did not wait for the driver (%.2fx real time)' % crept)
        time.sleep(TIMEOUT + 0.5)          # released: free again
        t0w, t0 = time.monotonic(), rospy.get_time()
        time.sleep(1.0)
        free = (rospy.get_time() - t0) / (time.monotonic() - t0w)
        self.assertGreater(free, FREE, 'it still waits for a driver silent for %.0f s' % (TIMEOUT + 1.5))
        pub.unregister()

    def test_4_a_driver_that_leaves_is_not_waited_for(self):
        pub = new_driver()
        self.assertTrue(wait_connected(pub))
        pub.publish(Twist())
        time.sleep(0.3)
        t0w, t0 = time.monotonic(), rospy.get_time()
        time.sleep(0.5)
        self.assertLess((rospy.get_time() - t0) / (time.monotonic() - t0w), 1.0,
                        'the simulator should be waiting for the driver')
        pub.unregister()
        time.sleep(0.5)                    # far less than ~pace_timeout
        t0w, t0 = time.monotonic(), rospy.get_time()
        time.sleep(1.0)
        free = (rospy.get_time() - t0) / (time.monotonic() - t0w)
        self.assertGreater(free, FREE, 'a disconnected driver is still waited for (%.1fx)' % free)


if __name__ == '__main__':
    rospy.init_node('test_pacing')
    rostest.rosrun('headless_turtlesim', 'pacing', Pacing)
