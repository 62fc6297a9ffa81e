"""robot_nodes' commands of a tick in one formation_msgs/TeamCommands (~team_cmd_vel,
formation_bringup.command_batch): without a master, on fake rospy publishers."""
import threading

import rospy
from geometry_msgs.msg import Twist

from formation_bringup.command_batch import CommandBatch, publish_except


class Conn:
    def __init__(self, endpoint_id):
        self.endpoint_id = endpoint_id


class Impl:
    """The part of rospy's _PublisherImpl that publish_except uses."""

    def __init__(self, *subscribers):
        self.connections = [Conn(s) for s in subscribers]
        self.sent = []      # (subscriber, message)
        self.locked = 0

    def acquire(self):
        self.locked += 1

    def release(self):
        self.locked -= 1

    def publish(self, msg, connection_override=None):
        assert self.locked == 1, 'written outside the publisher lock'
        self.sent.append((connection_override.endpoint_id, msg))


class Pub:
    def __init__(self, *subscribers):
        self.impl = Impl(*subscribers)
        self.published = []

    def publish(self, msg):
        self.published.append(msg)


def twist(v, w):
    msg = Twist()
    msg.linear.x, msg.angular.z = v, w
    return msg


def test_publish_except_skips_the_reader_only():
    pub = Pub('/turtlesim', '/record', '/rostopic_1')
    m = twist(0.3, 0.1)
    publish_except(pub, m, '/turtlesim')
    assert pub.impl.sent == [('/record', m), ('/rostopic_1', m)] and not pub.published
    alone = Pub('/turtlesim')
    publish_except(alone, m, '/turtlesim')
    assert alone.impl.sent == [] and alone.published == [], 'nobody else subscribes: nothing is written'


def test_publish_except_without_rospy_internals_publishes_to_all():
    class Plain:
        def __init__(self):
            self.published = []

        def publish(self, msg):
            self.published.append(msg)
    pub = Plain()
    publish_except(pub, twist(1, 0), '/turtlesim')
    assert len(pub.published) == 1


def test_a_round_of_ticks_sends_its_commands_in_one_message():
    rospy.rostime.set_rostime_initialized(True)
    out = Pub()
    batch = CommandBatch('/team_cmd_vel', '/turtlesim', publisher=out)
    p0, p1 = Pub('/turtlesim', '/record'), Pub('/turtlesim')
    b0, b1 = batch.publisher('turtle0', p0), batch.publisher('turtle1', p1)
    batch.begin()
    b0.publish(twist(0.5, 0.0))
    b1.publish(twist(0.0, -1.0))
    assert out.published == [], 'sent before the round ended'
    batch.end()
    assert len(out.published) == 1
    msg = out.published[0]
    assert msg.names == ['turtle0', 'turtle1']
    assert [(c.linear.x, c.angular.z) for c in msg.commands] == [(0.5, 0.0), (0.0, -1.0)]
    # each robot's own cmd_vel still reaches every other subscriber, not the simulator
    assert [s for s, _ in p0.impl.sent] == ['/record'] and p1.impl.sent == []
    # an empty round sends nothing; a command outside a round goes to everyone, as before
    batch.begin()
    batch.end()
    assert len(out.published) == 1
    b0.publish(twist(0.0, 0.0))
    assert len(p0.published) == 1 and len(out.published) == 1


def test_each_tick_thread_has_its_own_round():
    rospy.rostime.set_rostime_initialized(True)
    out = Pub()
    batch = CommandBatch('/team_cmd_vel', '/turtlesim', publisher=out)
    b0 = batch.publisher('turtle0', Pub('/turtlesim'))
    b1 = batch.publisher('turtle1', Pub('/turtlesim'))
    batch.begin()
    b0.publish(twist(1, 0))
    other = threading.Thread(target=lambda: b1.publish(twist(2, 0)))   # not in a round: to everyone
    other.start()
    other.join()
    batch.end()
    assert [m.names for m in out.published] == [['turtle0']]


def test_a_round_carries_its_ticks_stamp():
    """The stamp of the team_poses a round answers, whenever the batch is sent: what the
    simulator's ~pipelined acts on (pacing.Pipeline)."""
    rospy.rostime.set_rostime_initialized(True)
    rospy.rostime._set_rostime(rospy.Time(5, 0))
    out = Pub()
    batch = CommandBatch('/team_cmd_vel', '/turtlesim', publisher=out)
    b0 = batch.publisher('turtle0', Pub('/turtlesim'))
    batch.begin(rospy.Time(4, 992000000))
    b0.publish(twist(1, 0))
    batch.end()
    batch.begin()                  # a round of a timer without a stamp: the time it is sent
    b0.publish(twist(1, 0))
    batch.end()
    assert [m.header.stamp for m in out.published] == [rospy.Time(4, 992000000), rospy.Time(5, 0)]
