#!/usr/bin/env python3
"""rostest: while the process of every robot's nodes (robot_nodes) is frozen, the paced simulator
does not run on without their commands: simulated time advances by no more than the creep (one
step per 0.25 wall s) lets through, and the robots do not drive on their last command."""
import os
import signal
import sys
import threading
import time
import unittest

import rospy
import rostest
from turtlesim.msg import Pose

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from respawn_check import pid_of  # noqa: E402
from formation_common.status import StatusWatcher  # noqa: E402

STEP = 0.016        # s, one simulator step
CREEP = 0.25        # wall s per step let through while the simulator waits (headless_turtlesim.pacing)
LEAD = 4            # steps a command keeps it going (pace 0.05 s)


class FrozenRobots(unittest.TestCase):
    def test_a_frozen_robot_side_holds_the_simulated_time(self):
        wall_limit = rospy.get_param('~wall_limit', 120.0)
        freeze = rospy.get_param('~freeze', 3.0)
        deadline = time.monotonic() + wall_limit
        st = StatusWatcher('formation_stabilization/status').wait(wall_timeout=wall_limit)
        self.assertIsNotNone(st, 'no status of the formation node')
        lock = threading.Lock()
        moving = threading.Event()
        last = {}

        def on_pose(msg, agent):
            with lock:
                last[agent] = (rospy.get_time(), msg.x, msg.y)
            if abs(msg.linear_velocity) > 0.2:
                moving.set()
        subs = [rospy.Subscriber('/%s/pose' % a, Pose, on_pose, a) for a in st.agents]
        self.assertTrue(moving.wait(max(1.0, deadline - time.monotonic())), 'no turtle drove at 0.2 m/s')
        pid = pid_of('/robot_nodes')
        os.kill(pid, signal.SIGSTOP)
        try:
            time.sleep(0.3)                       # what was on its way is in
            t0 = rospy.get_time()
            with lock:
                before = dict(last)
            time.sleep(freeze)
            t1 = rospy.get_time()
            with lock:
                after = dict(last)
        finally:
            os.kill(pid, signal.SIGCONT)
        for s in subs:
            s.unregister()
        bound = (freeze / CREEP + 2 * LEAD + 2) * STEP
        rospy.loginfo('frozen_robots: %.1f wall s frozen, %.3f s simulated (bound %.3f)' % (freeze, t1 - t0, bound))
        self.assertLessEqual(t1 - t0, bound, 'the simulator ran %.2f s of simulated time on while the robots '
                             'were frozen %.1f wall s (at most %.2f: it should wait for their commands)'
                             % (t1 - t0, freeze, bound))
        for agent, (_, x, y) in after.items():
            if agent in before:
                moved = ((x - before[agent][1]) ** 2 + (y - before[agent][2]) ** 2) ** 0.5
                self.assertLess(moved, 0.5 * bound + 0.01, '%s drove %.2f m while its nodes were frozen' % (agent, moved))


if __name__ == '__main__':
    rospy.init_node('frozen_robots_check')
    rostest.rosrun('formation_bringup', 'frozen_robots_check', FrozenRobots)
