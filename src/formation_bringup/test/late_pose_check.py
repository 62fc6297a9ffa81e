#!/usr/bin/env python3
"""rostest: the central safety_filter counts a pose's age from its stamp (late_pose.test).

turtle0 at (4, 5) facing +x and turtle1 at (5.4, 5) facing -x both want 0.5 m/s: their
look-ahead points are 1.2 m apart, outside the barrier's reach at that speed, so on fresh poses
the filter passes both commands unchanged. The same poses stamped ``~age`` s ago are each
max_linear x age closer in the worst case, and the filter must change the commands."""
import threading
import time
import unittest

import rospy
import rostest
from geometry_msgs.msg import PoseStamped, Twist

POSES = {'turtle0': (4.0, 5.0, 0.0, 1.0), 'turtle1': (5.4, 5.0, 1.0, 0.0)}   # x, y, qz, qw
WANTED = 0.5
SETTLE = 1.0        # wall s of each phase before its commands count
PHASE = 3.0         # wall s of each phase


class LatePose(unittest.TestCase):
    def setUp(self):
        self.lock = threading.Lock()
        self.cmds = {a: [] for a in POSES}
        self.subs = [rospy.Subscriber('/%s/cmd_vel' % a, Twist, self.on_cmd, a) for a in POSES]
        self.pose_pubs = {a: rospy.Publisher('/%s/robot_pose' % a, PoseStamped, queue_size=1) for a in POSES}
        self.want_pubs = {a: rospy.Publisher('/%s/cmd_vel_wanted' % a, Twist, queue_size=1) for a in POSES}

    def tearDown(self):
        for s in self.subs:
            s.unregister()

    def on_cmd(self, msg, agent):
        with self.lock:
            self.cmds[agent].append((time.monotonic(), msg.linear.x, msg.angular.z))

    def drive(self, age):
        """Publish both poses stamped ``age`` s ago and both wanted commands at 20 Hz for
        PHASE s; returns every cmd_vel (v, w) per agent received after SETTLE s."""
        start = time.monotonic()
        rate = rospy.Rate(20)
        while time.monotonic() - start < PHASE and not rospy.is_shutdown():
            stamp = rospy.Time.now() - rospy.Duration(age)
            for a, (x, y, qz, qw) in POSES.items():
                p = PoseStamped()
                p.header.stamp, p.header.frame_id = stamp, 'world'
                p.pose.position.x, p.pose.position.y = x, y
                p.pose.orientation.z, p.pose.orientation.w = qz, qw
                self.pose_pubs[a].publish(p)
                w = Twist()
                w.linear.x = WANTED
                self.want_pubs[a].publish(w)
            rate.sleep()
        with self.lock:
            return {a: [(v, w) for t, v, w in c if t >= start + SETTLE] for a, c in self.cmds.items()}

    def test_an_old_pose_widens_the_barrier(self):
        deadline = time.monotonic() + 30.0
        while any(p.get_num_connections() == 0 for p in list(self.pose_pubs.values()) + list(self.want_pubs.values())):
            self.assertLess(time.monotonic(), deadline, 'safety_filter did not subscribe to the poses and commands')
            time.sleep(0.1)
        fresh = self.drive(0.0)
        for a, c in fresh.items():
            self.assertTrue(c, 'no cmd_vel for %s on fresh poses' % a)
            self.assertTrue(all(abs(v - WANTED) < 1e-6 and abs(w) < 1e-6 for v, w in c),
                            '%s: fresh poses 1.2 m apart at 0.5 m/s were changed: %s' % (a, c[:3]))
        age = rospy.get_param('~age')
        old = self.drive(age)
        for a, c in old.items():
            self.assertTrue(c, 'no cmd_vel for %s on old poses' % a)
            self.assertTrue(all(abs(v - WANTED) > 0.02 or abs(w) > 0.02 for v, w in c),
                            '%s: poses %.2f s old were taken as current (commands unchanged: %s)'
                            % (a, age, c[:3]))


if __name__ == '__main__':
    rospy.init_node('late_pose_check')
    rostest.rosrun('formation_bringup', 'late_pose', LatePose)
