#!/usr/bin/env python3
"""rostest client of pose_conv_node: Pose in, robot_pose and tf out, NaN dropped."""
import math
import threading
import time
import unittest

import rospy
import rostest
from geometry_msgs.msg import PoseStamped
from tf2_msgs.msg import TFMessage
from turtlesim.msg import Pose


class PoseConvClientTest(unittest.TestCase):
    """Talks to the node in /turtle2 as the simulator and a consumer would."""

    @classmethod
    def setUpClass(cls):
        cls.lock = threading.Lock()
        cls.poses = []
        cls.tfs = []
        cls.pub = rospy.Publisher('pose', Pose, queue_size=10)
        rospy.Subscriber('robot_pose', PoseStamped, cls._on_pose)
        rospy.Subscriber('/tf', TFMessage, cls._on_tf)
        deadline = time.monotonic() + 10.0
        while cls.pub.get_num_connections() == 0 and time.monotonic() < deadline:
            time.sleep(0.05)

    @classmethod
    def _on_pose(cls, msg):
        with cls.lock:
            cls.poses.append(msg)

    @classmethod
    def _on_tf(cls, msg):
        with cls.lock:
            cls.tfs.extend(t for t in msg.transforms if t.child_frame_id == 'turtle2/base_link')

    def _publish_until(self, pose, pred, timeout=15.0):
        """Publish ``pose`` every 0.1 s until pred() holds or the wall-clock deadline passes."""
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            self.pub.publish(pose)
            time.sleep(0.1)
            with self.lock:
                if pred():
                    return True
        return False

    def test_1_converts_pose_and_tf(self):
        with self.lock:
            del self.poses[:], self.tfs[:]
        sent = Pose(x=3.0, y=4.5, theta=math.pi / 2, linear_velocity=0.2, angular_velocity=0.1)
        before = rospy.Time.now()
        self.assertTrue(self._publish_until(sent, lambda: self.poses and self.tfs),
                        'no robot_pose or tf received')
        with self.lock:
            p, t = self.poses[-1], self.tfs[-1]
        self.assertEqual(p.header.frame_id, 'world')
        self.assertGreaterEqual(p.header.stamp, before)
        self.assertAlmostEqual(p.pose.position.x, 3.0)
        self.assertAlmostEqual(p.pose.position.y, 4.5)
        self.assertEqual(p.pose.position.z, 0.0)
        q = p.pose.orientation
        self.assertAlmostEqual(q.x, 0.0)
        self.assertAlmostEqual(q.y, 0.0)
        self.assertAlmostEqual(q.z, math.sqrt(0.5))
        self.assertAlmostEqual(q.w, math.sqrt(0.5))
        self.assertEqual(t.header.frame_id, 'world')
        self.assertEqual(t.child_frame_id, 'turtle2/base_link')
        self.assertAlmostEqual(t.transform.translation.x, 3.0)
        self.assertAlmostEqual(t.transform.translation.y, 4.5)
        self.assertAlmostEqual(t.transform.rotation.z, math.sqrt(0.5))

    def test_2_drops_nan_and_survives(self):
        with self.lock:
            del self.poses[:], self.tfs[:]
        for bad in (Pose(x=float('nan'), y=1.0, theta=0.0), Pose(x=1.0, y=1.0, theta=float('inf'))):
            for _ in range(5):
                self.pub.publish(bad)
                time.sleep(0.05)
        time.sleep(0.5)
        with self.lock:
            self.assertEqual(self.poses, [], 'a non-finite pose was republished')
            self.assertEqual(self.tfs, [], 'a non-finite pose went to tf')
        # Still alive: a good pose after the bad ones comes through.
        good = Pose(x=1.0, y=2.0, theta=-math.pi / 2)
        self.assertTrue(self._publish_until(good, lambda: bool(self.poses)), 'node died')
        with self.lock:
            p = self.poses[-1]
        self.assertAlmostEqual(p.pose.orientation.z, -math.sqrt(0.5))


if __name__ == '__main__':
    rospy.init_node('pose_conv_client')
    rostest.rosrun('pose_conv', 'pose_conv_client', PoseConvClientTest)
