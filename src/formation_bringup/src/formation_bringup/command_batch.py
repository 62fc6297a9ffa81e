"""One message of every command a robot_nodes tick gives its robots' bases (``~team_cmd_vel``).

At fifty turtles in one process, one cmd_vel delivery per robot per control period was the
largest part of the loop's serial chain: robot_nodes wrote fifty messages and the simulator
read fifty, one after the other, each period. With ``~team_cmd_vel`` set, each tick loop
collects the commands its robots' last layer (the robot's own filter, or its controller without
one) publishes, and sends them at the end of the round in one ``formation_msgs/TeamCommands``,
which the headless simulator (its own ``~team_cmd_vel``) applies to each named turtle exactly as
it applies a cmd_vel. Each robot's ``cmd_vel`` is still published, to every subscriber but the
simulator (``~team_cmd_vel_reader``): a bag, rostopic or a test sees it as before; with nobody
else subscribed nothing is serialised. A command published outside a tick (the last zero at
shutdown) goes to every subscriber, the simulator too, as before.

The per-connection skip is formation_common.tick.publish_except (rospy 1.15's publisher
internals; with a rospy that has them not it publishes to all, and the simulator then applies
each command twice, the same command at the same step: correct, only slower).
"""
import threading

import rospy
from formation_msgs.msg import TeamCommands

from formation_common.tick import loop_publisher, publish_except


class CommandBatch:
    """The commands of one round of ticks, per tick thread, sent in one TeamCommands."""

    def __init__(self, topic, reader, publisher=None):
        self.reader = reader           # the node that reads the batch instead of each cmd_vel
        self.pub = publisher if publisher is not None else loop_publisher(topic, TeamCommands)
        self.local = threading.local()

    def begin(self, stamp=None):
        """A round starts; ``stamp``: its tick's time (the /team_poses it answers), which the
        batch carries (the simulator's ~pipelined acts on it), else the time it is sent."""
        self.local.items = []
        self.local.stamp = stamp

    def end(self):
        items, self.local.items = getattr(self.local, 'items', None), None
        if not items:
            return
        msg = TeamCommands()
        stamp = getattr(self.local, 'stamp', None)
        msg.header.stamp = stamp if stamp is not None else rospy.Time.now()
        for name, cmd in items:
            msg.names.append(name)
            msg.commands.append(cmd)
        self.pub.publish(msg)

    def publisher(self, name, pub):
        """``pub`` (robot ``name``'s base command publisher) wrapped: inside a round of ticks
        its commands go into the batch, and to every other subscriber of its topic."""
        return BatchedPublisher(self, name, pub)


class BatchedPublisher:
    """A cmd_vel publisher whose messages, during a tick, also go into a CommandBatch."""

    def __init__(self, batch, name, pub):
        self.batch, self.name, self.pub = batch, name, pub

    def publish(self, msg):
        items = getattr(self.batch.local, 'items', None)
        if items is None:              # outside a tick (shutdown's last zero): to everyone
            self.pub.publish(msg)
            return
        items.append((self.name, msg))
        publish_except(self.pub, msg, self.batch.reader)
