#!/usr/bin/env python3
"""rostest: turtlesim's draw_square tutorial re-done in rospy; it only knows turtlesim's interface.

It calls /reset, drives turtle1 around one 2 m square from its poses with a 16 ms timer, the way
tutorials/draw_square.cpp does, and checks that every pose is what turtlesim would publish.
"""
import math
import threading
import time
import unittest

import rospy
import rostest
from geometry_msgs.msg import Twist
from std_srvs.srv import Empty
from turtlesim.msg import Pose

PI = 3.14159265


class Square:
    """draw_square.cpp's state machine: forward 2 m, stop, turn 90 degrees, stop, four times."""

    def __init__(self):
        self.pub = rospy.Publisher('turtle1/cmd_vel', Twist, queue_size=1)
        self.lock = threading.Lock()
        self.pose, self.goal, self.state, self.sides = None, None, 'forward', 0
        self.poses = []
        self.sub = rospy.Subscriber('turtle1/pose', Pose, self.on_pose)

    def on_pose(self, p):
        with self.lock:
            self.pose = p
            self.poses.append(p)

    def command(self, linear, angular):
        t = Twist()
        t.linear.x, t.angular.z = linear, angular
        self.pub.publish(t)

    def reached(self):
        p, g = self.pose, self.goal
        return abs(p.x - g[0]) < 0.1 and abs(p.y - g[1]) < 0.1 and abs(p.theta - g[2]) < 0.01

    def stopped(self):
        return self.pose.angular_velocity < 0.0001 and self.pose.linear_velocity < 0.0001

    def forward_goal(self):
        p = self.pose
        self.goal = (math.cos(p.theta) * 2 + p.x, math.sin(p.theta) * 2 + p.y, p.theta)

    def tick(self, _event):
        with self.lock:
            if self.pose is None or self.sides >= 4:
                return
            if self.goal is None:
                self.forward_goal()
            if self.state == 'forward':
                if self.reached():
                    self.state = 'stop_forward'
                    self.command(0, 0)
                else:
                    self.command(1.0, 0.0)
            elif self.state == 'stop_forward':
                if self.stopped():
                    th = self.pose.theta + PI / 2.0
                    th -= 2 * PI * math.floor((th + PI) / (2 * PI))
                    self.goal = (self.pose.x, self.pose.y, th)
                    self.state = 'turn'
                else:
                    self.command(0, 0)
            elif self.state == 'turn':
                if self.reached():
                    self.state = 'stop_turn'
                    self.command(0, 0)
                else:
                    self.command(0.0, 0.4)
            elif self.state == 'stop_turn':
                if self.stopped():
                    self.sides += 1
                    self.forward_goal()
                    self.state = 'forward'
                else:
                    self.command(0, 0)


def step_error(a, b, steps):
    """How far pose b is from what turtlesim gives after `steps` ticks from a, at b's velocities."""
    x, y, th = a.x, a.y, a.theta
    for _ in range(steps):
        th = th + b.angular_velocity * 0.016
        th -= 2 * PI * math.floor((th + PI) / (2 * PI))
        x += math.cos(th) * b.linear_velocity * 0.016
        y += math.sin(th) * b.linear_velocity * 0.016
    dth = math.atan2(math.sin(b.theta - th), math.cos(b.theta - th))
    return max(abs(b.x - x), abs(b.y - y), abs(dth))


class DrawSquare(unittest.TestCase):
    def test_square(self):
        rospy.wait_for_service('reset', timeout=20)
        rospy.ServiceProxy('reset', Empty)()
        sq = Square()
        timer = rospy.Timer(rospy.Duration(0.016), sq.tick)
        deadline = time.monotonic() + 60
        while sq.sides < 4 and time.monotonic() < deadline:
            time.sleep(0.1)
        timer.shutdown()
        self.assertEqual(sq.sides, 4, 'the square was not finished in 60 s')
        with sq.lock:
            poses = list(sq.poses)
        start, end = poses[0], poses[-1]
        self.assertAlmostEqual(start.x, 5.544445, places=5)
        self.assertAlmostEqual(start.y, 5.544445, places=5)
        self.assertLess(math.hypot(end.x - start.x, end.y - start.y), 0.3)
        self.assertAlmostEqual(max(p.x for p in poses), start.x + 2.0, delta=0.15)
        self.assertAlmostEqual(max(p.y for p in poses), start.y + 2.0, delta=0.15)
        # Every step is turtlesim's: heading first, then position, with the velocities it reports.
        # On wall time the publisher keeps turtlesim's queue of 1, so a loaded machine loses
        # poses: a pair may be n > 1 steps apart. Such a pair is checked for whole steps at b's
        # velocities, unless the command changed inside the gap (a's velocities differ), which
        # the two poses cannot show.
        worst, dropped, unchecked = 0.0, 0, 0
        for a, b in zip(poses, poses[1:]):
            self.assertGreaterEqual(b.theta, -PI)
            self.assertLess(b.theta, PI)
            if step_error(a, b, 1) <= 1e-5:
                continue
            dropped += 1
            err = min(step_error(a, b, n) for n in range(2, 11))
            if err > 1e-5 and (a.linear_velocity, a.angular_velocity) != (b.linear_velocity, b.angular_velocity):
                unchecked += 1
                continue
            worst = max(worst, err)
        self.assertLess(worst, 1e-5, 'a pose differs from turtlesim kinematics by %g' % worst)
        self.assertLess(dropped, len(poses) // 2, 'most poses lost: %d of %d' % (dropped, len(poses)))
        self.assertLess(unchecked, 10, '%d gaps across a command change' % unchecked)
        self.assertGreater(len(poses), 600)


if __name__ == '__main__':
    rospy.init_node('draw_square')
    rostest.rosrun('headless_turtlesim', 'draw_square', DrawSquare)
