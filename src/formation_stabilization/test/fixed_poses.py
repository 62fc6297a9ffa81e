"""Test fixture of the formation node's rostests: publishes fixed robot_poses on a timer, well
inside ~stale_timeout, and collects the goals the node answers with."""
import math
import threading
import time

import rospy
from geometry_msgs.msg import PoseStamped


class FixedPoses:
    """Every agent's robot_pose held at ``positions``; the latest goal of each agent kept."""

    def __init__(self, agents, positions, period=0.05):
        self.agents = list(agents)
        self.positions = [tuple(map(float, p)) for p in positions]
        self.cond = threading.Condition()
        self.goals = {}                 # agent index -> (x, y, frame_id, orientation w)
        self.subs = [rospy.Subscriber('/%s/goal' % n, PoseStamped, self._on_goal, i, queue_size=1)
                     for i, n in enumerate(self.agents)]
        self.pubs = [rospy.Publisher('/%s/robot_pose' % n, PoseStamped, queue_size=1) for n in self.agents]
        self.timer = rospy.Timer(rospy.Duration(period), self._publish)

    def _on_goal(self, msg, i):
        with self.cond:
            self.goals[i] = (msg.pose.position.x, msg.pose.position.y, msg.header.frame_id, msg.pose.orientation.w)
            self.cond.notify_all()

    def _publish(self, _event):
        for i, pub in enumerate(self.pubs):
            m = PoseStamped()
            m.header.stamp = rospy.Time.now()
            m.header.frame_id = 'world'
            m.pose.position.x, m.pose.position.y = self.positions[i]
            m.pose.orientation.w = 1.0
            pub.publish(m)

    def clear(self):
        with self.cond:
            self.goals.clear()

    def worst(self, expect):
        """Largest distance of an agent's latest goal from ``expect`` (inf while one is missing)."""
        if len(self.goals) < len(self.agents):
            return float('inf')
        return max(math.hypot(self.goals[i][0] - expect[i][0], self.goals[i][1] - expect[i][1])
                   for i in range(len(self.agents)))

    def wait_goals(self, expect, timeout=10.0, tol=1e-9):
        """Waits (woken by every goal) until every agent's latest goal is within ``tol`` of
        ``expect``; returns the worst error then, or at the wall-clock timeout."""
        deadline = time.monotonic() + timeout
        with self.cond:
            while True:
                worst = self.worst(expect)
                left = deadline - time.monotonic()
                if worst < tol or left <= 0:
                    return worst
                self.cond.wait(min(left, 1.0))
