"""robot_nodes' TeamPoseFeed (~pose_source team_poses): each hosted pose_conv gets its robot's
pose from /team_poses once per new stamp, and nothing of a robot it does not host."""
import rospy
from formation_msgs.msg import TeamPoses
from geometry_msgs.msg import Pose2D

from formation_bringup.robot_nodes import TeamPoseFeed


class Conv:
    def __init__(self):
        self.got = []

    def convert(self, x, y, theta, stamp=None):
        self.got.append((x, y, theta))


def team(t, poses, stamps=None):
    msg = TeamPoses()
    msg.header.frame_id = 'world'
    msg.header.stamp = rospy.Time.from_sec(t)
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


class StampedConv:
    """A pose_conv whose convert gives its robot_pose message, stamped ``t`` (pose_conv's own
    conversion: the position as it is, the heading as a quaternion)."""

    def __init__(self, t):
        self.t = t

    def convert(self, x, y, theta, stamp=None):
        import math
        from geometry_msgs.msg import PoseStamped
        out = PoseStamped()
        out.header.stamp, out.header.frame_id = rospy.Time.from_sec(self.t), 'world'
        out.pose.position.x, out.pose.position.y = x, y
        out.pose.orientation.z, out.pose.orientation.w = math.sin(theta / 2), math.cos(theta / 2)
        return out


class Pub:
    def __init__(self):
        self.sent = []

    def publish(self, msg):
        self.sent.append(msg)


def test_every_robot_pose_of_a_message_goes_out_in_one_batch():
    import math
    batch = Pub()
    feed = TeamPoseFeed({'turtle0': StampedConv(7.0), 'turtle1': StampedConv(7.0), 'turtle2': Conv()},
                        topic=None, batch=batch)
    feed.on_team(team(1.0, {'turtle0': (1, 2, 0.5), 'turtle1': (3, 4, -2.5), 'turtle2': (5, 6, 0),
                            'turtle9': (5, 5, 0)}))
    assert len(batch.sent) == 1
    msg = batch.sent[0]
    # turtle2's pose was dropped by its pose_conv (convert gave None), turtle9 is not hosted
    assert msg.names == ['turtle0', 'turtle1'] and msg.header.frame_id == 'world'
    assert [(p.x, p.y) for p in msg.poses] == [(1, 2), (3, 4)]
    assert [round(p.theta, 9) for p in msg.poses] == [0.5, -2.5]
    assert [t.to_sec() for t in msg.stamps] == [7.0, 7.0]        # each robot_pose's own stamp
    # nothing new of any hosted robot: no batch at all (not an empty one)
    feed.on_team(team(1.0, {'turtle0': (1, 2, 0.5), 'turtle1': (3, 4, -2.5)}))
    assert len(batch.sent) == 1
    # only turtle1 new: a batch of turtle1 alone, so turtle0 is not made to look fresh
    feed.on_team(team(1.05, {'turtle0': (1, 2, 0.5), 'turtle1': (3.1, 4, -2.5)}, stamps=[1.0, 1.05]))
    assert [m.names for m in batch.sent] == [['turtle0', 'turtle1'], ['turtle1']]
    assert math.isclose(batch.sent[-1].poses[0].x, 3.1)


def test_with_event_ticks_each_round_sees_the_poses_of_the_message_that_completes_its_period():
    """Under simulated time robot_nodes ticks on team_poses (formation_common.tick.EventTicks):
    after the message's /clock has come and its poses are converted, in the same thread."""
    import rospy.rostime
    from formation_common.tick import EventTicks

    saved = rospy.rostime._rostime_current, rospy.rostime._rostime_initialized
    rospy.rostime.set_rostime_initialized(True)
    try:
        a = Conv()
        seen = []

        class Controller:
            def tick(self):
                seen.append((rospy.rostime.get_rostime().to_sec(), a.got[-1] if a.got else None))

        feed = TeamPoseFeed({'turtle0': a}, topic=None, ticks=EventTicks([Controller()], 20.0))
        rospy.rostime._set_rostime(rospy.Time.from_sec(0.064))     # this step's /clock
        feed.on_team(team(0.064, {'turtle0': (1, 2, 0)}))
        rospy.rostime._set_rostime(rospy.Time.from_sec(0.080))
        feed.on_team(team(0.080, {'turtle0': (1.5, 2, 0)}))         # inside the period: no tick
        rospy.rostime._set_rostime(rospy.Time.from_sec(0.112))
        feed.on_team(team(0.112, {'turtle0': (2, 2, 0)}))
        assert seen == [(0.064, (1, 2, 0)), (0.112, (2, 2, 0))]
    finally:
        rospy.rostime._rostime_current, rospy.rostime._rostime_initialized = saved


def test_with_the_goal_lockstep_robot_poses_carry_the_team_poses_stamps():
    """~team_goals: every robot pose stamped as team_poses stamps it and the batch as the message,
    and each batch noted for the answer the next round waits for."""
    got, noted = [], []

    class Conv0:
        def convert(self, x, y, theta, stamp=None):
            got.append(stamp)
            return StampedConv(9.0).convert(x, y, theta)

    class Lock:
        def published(self, stamp, publisher):
            noted.append((stamp.to_sec(), publisher))

    batch = Pub()
    feed = TeamPoseFeed({'turtle0': Conv0()}, topic=None, batch=batch, lock=Lock())
    feed.on_team(team(1.5, {'turtle0': (1, 2, 0)}, stamps=[1.45]))
    assert [t.to_nsec() for t in got] == [rospy.Time.from_sec(1.45).to_nsec()]
    assert batch.sent[0].header.stamp.to_sec() == 1.5 and noted == [(1.5, batch)]
