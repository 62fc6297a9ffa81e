"""robot_nodes' TeamPoseFeed (~pose_source team_poses): each hosted pose_conv gets its robot's
pose from /team_poses once per new stamp, and nothing of a robot it does not host."""
import rospy
from formation_msgs.msg import TeamPoses
from geometry_msgs.msg import Pose2D

from formation_bringup.robot_nodes import TeamPoseFeed


class Conv:
    def __init__(self):
        self.got = []

    def convert(self, x, y, theta):
        self.got.append((x, y, theta))


def team(t, poses, stamps=None):
    msg = TeamPoses()
    msg.header.frame_id = 'world'
    msg.names = list(poses)
    msg.poses = [Pose2D(*p) for p in poses.values()]
    msg.stamps = [rospy.Time.from_sec(s) for s in (stamps or [t] * len(poses))]
    return msg


def test_each_hosted_robot_converted_once_per_new_stamp():
    a, b = Conv(), Conv()
    feed = TeamPoseFeed({'turtle0': a, 'turtle1': b}, topic=None)
    feed.on_team(team(1.0, {'turtle0': (1, 2, 0.5), 'turtle1': (3, 4, 0.0), 'turtle9': (5, 5, 0)}))
    assert a.got == [(1, 2, 0.5)] and b.got == [(3, 4, 0.0)]          # turtle9 is not hosted here
    # turtle1's stream gave nothing new (a late localization: the same stamp again): no new robot_pose
    feed.on_team(team(1.05, {'turtle0': (1.1, 2, 0.5), 'turtle1': (3, 4, 0.0)}, stamps=[1.05, 1.0]))
    assert a.got[-1] == (1.1, 2, 0.5) and len(a.got) == 2 and len(b.got) == 1
    # a stamp behind by less than a second is an older pose: skipped
    feed.on_team(team(1.02, {'turtle0': (0, 0, 0)}))
    assert len(a.got) == 2
    # a clock gone back by more (the simulator restarted): taken
    feed.on_team(team(0.02, {'turtle0': (6, 6, 0)}))
    assert a.got[-1] == (6, 6, 0)


def test_inconsistent_message_ignored():
    a = Conv()
    feed = TeamPoseFeed({'turtle0': a}, topic=None)
    msg = team(1.0, {'turtle0': (1, 2, 0)})
    msg.stamps = []
    feed.on_team(msg)
    assert a.got == []
    feed.on_team(team(1.0, {'turtle0': (1, 2, 0)}))
    assert a.got == [(1, 2, 0)]
