"""Every turtle's pose in one formation_msgs/TeamPoses at a fixed rate of the simulator's time
(``~team_poses_rate``): what a motion-capture system gives a lab, and what the per-robot safety
filters read their neighbours from, instead of one subscription per pair of robots."""
import math

import rospy
from formation_msgs.msg import TeamPoses
from geometry_msgs.msg import Pose2D

from headless_turtlesim.kinematics import DT


class TeamPosesPublisher:
    """Publishes ``team_poses`` at the first step at or after each multiple of 1/rate s."""

    def __init__(self, rate, frame_id='world', topic='team_poses', publisher=None):
        self.period = 1.0 / rate
        self.frame_id = frame_id
        self.next = None
        # ``publisher(topic, TeamPoses)``: under simulated time the node passes its unqueued one,
        # as for the turtles' poses: a queued publisher hands the message to a writer thread per
        # connection, which the step thread may outrun (poses half a second late at 50x real time,
        # while the commands, which pace the simulator, kept coming); on wall time rospy's queue of 1
        self.pub = publisher(topic, TeamPoses) if publisher is not None else \
            rospy.Publisher(topic, TeamPoses, queue_size=1)

    def step(self, now, stamp, names, poses, ages=None):
        """``now`` s of the clock the simulator steps on, ``stamp`` the rospy.Time of the step,
        ``names`` and ``poses`` (x, y, theta, ...) of every turtle; ``ages`` how many steps
        before this one each pose was taken (default: all now), for its own stamp."""
        if self.next is not None and now < self.next and self.next - now <= self.period:
            return
        # the next multiple of the period (also after time went back: a reset or restart)
        self.next = (math.floor(now / self.period + 1e-9) + 1) * self.period
        msg = TeamPoses()
        msg.header.stamp = stamp
        msg.header.frame_id = self.frame_id
        msg.names = list(names)
        msg.poses = [Pose2D(p[0], p[1], p[2]) for p in poses]
        if ages is None or not any(ages):
            msg.stamps = [stamp] * len(msg.names)
        else:
            msg.stamps = [stamp - rospy.Duration.from_sec(a * DT) for a in ages]
        self.pub.publish(msg)
