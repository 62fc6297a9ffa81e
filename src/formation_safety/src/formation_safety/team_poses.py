"""The team_poses node: every robot's robot_pose gathered into one TeamPoses message, for the
per-robot safety filters, where no localization publishes the team's poses itself.

A lab whose motion capture sees every robot publishes formation_msgs/TeamPoses itself (one
message per frame, each pose with its own stamp); the headless simulator publishes it
(~team_poses_rate). Where each robot's localization publishes only its own robot_pose, this node
subscribes to each (n subscriptions, not the n(n-1) of every filter seeing every robot) and
publishes them together at ~rate.

Private parameters (defaults):
    ~agents     list of the robots' names (default: those of the formation node's latched status)
    ~rate       messages per second, ROS time (20.0: the controllers' rate)
    ~frame_id   frame of every robot_pose and of the message (world)

Subscribes <agent>/robot_pose (geometry_msgs/PoseStamped) per agent; publishes team_poses
(formation_msgs/TeamPoses, relative: /team_poses at the root).
"""
import sys
import threading

import rospy
from geometry_msgs.msg import Pose2D, PoseStamped

from formation_common import params as checks
from formation_common.geometry import planar_pose
from formation_common.status import configured_agents
from formation_common.tick import run_ticks
from formation_common.throttle import every
from formation_msgs.msg import TeamPoses

LOG_PERIOD = 5.0


class TeamPosesNode:
    """The latest pose of every agent; one TeamPoses per tick with those seen so far."""

    def __init__(self, agents, frame_id):
        self.agents, self.frame_id = list(agents), frame_id.lstrip('/')
        self.lock = threading.Lock()
        self.latest = {}
        self.pub = rospy.Publisher('team_poses', TeamPoses, queue_size=1)
        self.subs = [rospy.Subscriber('%s/robot_pose' % a, PoseStamped, self.on_pose, a, queue_size=1)
                     for a in self.agents]

    def on_pose(self, msg, agent):
        pose = planar_pose(msg, self.frame_id)
        if pose is None:
            every(LOG_PERIOD, (id(self), agent), rospy.logwarn, 'team_poses: ignoring a %s/robot_pose in '
                  'frame %r or with a non-finite pose' % (agent, msg.header.frame_id))
            return
        with self.lock:
            self.latest[agent] = (Pose2D(*pose), msg.header.stamp)

    def tick(self):
        with self.lock:
            seen = [(a,) + self.latest[a] for a in self.agents if a in self.latest]
        if not seen:
            return
        msg = TeamPoses()
        msg.header.stamp = rospy.Time.now()
        msg.header.frame_id = self.frame_id
        msg.names = [a for a, _, _ in seen]
        msg.poses = [p for _, p, _ in seen]
        msg.stamps = [t for _, _, t in seen]
        self.pub.publish(msg)

    def time_jumped(self):
        """For run_ticks: a restarted simulator took ROS time back; the old poses go."""
        with self.lock:
            self.latest = {}


def main():
    """Runs the team_poses node until shutdown (see the module docstring)."""
    rospy.init_node('team_poses')
    agents = configured_agents()
    rate, frame_id = rospy.get_param('~rate', 20.0), rospy.get_param('~frame_id', 'world')
    problems = checks.named('~', [('agents', checks.names(agents)), ('rate', checks.number(rate, above=0.0)),
                                  ('frame_id', checks.frame(frame_id))])
    if problems:
        for name, reason in problems:
            rospy.logfatal('team_poses: bad parameter %s: %s' % (name, reason))
        sys.exit(1)
    node = TeamPosesNode(agents, frame_id)
    rospy.loginfo('team_poses: %d robots at %g Hz' % (len(agents), rate))
    threading.Thread(target=run_ticks, args=([node], float(rate)), name='ticks', daemon=True).start()
    rospy.spin()
