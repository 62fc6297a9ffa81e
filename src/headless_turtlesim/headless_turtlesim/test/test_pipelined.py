#!/usr/bin/env python3
"""rostest of ~pipelined (pipelined.test): a driver answers each /team_poses with a TeamCommands
stamped with it, after a random wall delay (0-15 ms, as a loaded robot_nodes would), a speed
that depends on the tick; turtle1 (heading 0) then moves between two team_poses by exactly the
sum, over the steps between them, of the speed of the latest tick at least DELAY + 1 steps
before each step: every command acted 4 steps after its tick (applied before the fifth), none
when it happened to come."""
import random
import threading
import time
import unittest

import rospy
import rostest
from formation_msgs.msg import TeamCommands, TeamPoses
from geometry_msgs.msg import Twist

STEP_NS = 16000000
DT = 0.016
DELAY = 4            # ceil(0.05 / 0.016): the steps from a tick to the step its command acts in
WARMUP = 10          # ticks before the pacer holds the simulator (it runs free until then)
TICKS = 80


def speed(tick):
    """The speed the driver asks at the tick of step ``tick`` (different from tick to tick)."""
    return 0.1 + 0.02 * (tick % 7)


class Pipelined(unittest.TestCase):
    def test_each_command_acts_at_a_fixed_step_after_its_tick(self):
        rng = random.Random(7)
        pub = rospy.Publisher('/team_cmd_vel', TeamCommands, queue_size=None)
        # as robot_nodes: the turtle's own cmd_vel has a publisher too (it sends the simulator
        # nothing), which tells the pacer that something still drives turtle1
        own = rospy.Publisher('/turtle1/cmd_vel', Twist, queue_size=1)
        seen, done = [], threading.Event()

        def on_team(msg):
            if done.is_set() or 'turtle1' not in msg.names:
                return
            step = (msg.header.stamp.to_nsec() + STEP_NS // 2) // STEP_NS
            seen.append((step, msg.poses[msg.names.index('turtle1')].x))
            time.sleep(rng.uniform(0.0, 0.015))          # a driver late by a varying wall time
            cmd = Twist()
            cmd.linear.x = speed(step)
            out = TeamCommands()
            out.header.stamp = msg.header.stamp
            out.names, out.commands = ['turtle1'], [cmd]
            pub.publish(out)
            if len(seen) >= TICKS:
                done.set()
        deadline = time.monotonic() + 60.0
        while (pub.get_num_connections() < 1 or own.get_num_connections() < 1) and time.monotonic() < deadline:
            time.sleep(0.01)
        sub = rospy.Subscriber('/team_poses', TeamPoses, on_team, queue_size=None)
        self.assertTrue(done.wait(60.0), 'only %d team_poses in 60 s' % len(seen))
        sub.unregister()
        ticks = [s for s, _ in seen]

        def acting(step):
            """The speed in force during ``step``: the latest tick at or before step - DELAY - 1."""
            before = [t for t in ticks if t <= step - DELAY - 1]
            return speed(before[-1]) if before else None
        checked = 0
        for (s1, x1), (s2, x2) in zip(seen[WARMUP:], seen[WARMUP + 1:]):
            want = sum(acting(s) * DT for s in range(s1 + 1, s2 + 1))
            self.assertAlmostEqual(x2 - x1, want, delta=1e-9, msg='steps %d-%d: moved %.9f m, the commands '
                                   'acting %d steps after their ticks give %.9f m' % (s1, s2, x2 - x1, DELAY, want))
            checked += 1
        self.assertGreater(checked, 50)


if __name__ == '__main__':
    rospy.init_node('test_pipelined')
    rostest.rosrun('headless_turtlesim', 'pipelined', Pipelined)
