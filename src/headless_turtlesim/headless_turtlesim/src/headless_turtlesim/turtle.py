"""One turtle's ROS interface: its topics, its set_pen and teleport services, its cmd_vel."""
import math

import rospy
from geometry_msgs.msg import Twist
from turtlesim.msg import Color, Pose
from turtlesim.srv import (SetPen, SetPenResponse, TeleportAbsolute, TeleportAbsoluteResponse,
                           TeleportRelative, TeleportRelativeResponse)

from headless_turtlesim.kinematics import valid
from headless_turtlesim.raster import DEFAULT_PEN, DEFAULT_WIDTH


class Turtle:
    """One turtle's ROS interface and pen; its kinematic state lives in the world's Swarm."""

    def __init__(self, world, name):
        self.name = name
        self.pen_on = True
        self.pen = DEFAULT_PEN
        self.width = DEFAULT_WIDTH
        self.teleports = []          # filled and emptied by the step thread only
        self.cmd = None              # latest (vx, vy, w, t), one atomic assignment by the callback
        self.applied = None
        self.last_dot = None         # pixel where the pen last stamped, to skip redrawing it
        self.last_warn = -math.inf
        self.alive = True
        self.base = None             # bases.BaseModel, or None: turtlesim's own (ideal)
        self.stream = None           # bases.PoseStream, or None: the true pose every step
        self.pose_msg = Pose()
        self.pending = None          # the latest pose not yet published (~publish_period)
        self.color_msg = Color()
        # On wall time, turtlesim's queue of 1. Under sim time, lockstep (see StepLoop.__init__):
        # every pose reaches every subscriber, and one that cannot keep up slows simulated time
        # instead of losing poses; a queued publisher also cost 4x the step rate with subscribers.
        if world.sim_time:
            self.pose_pub = world.internals.unqueued_publisher(name + '/pose', Pose)
            self.color_pub = world.internals.unqueued_publisher(name + '/color_sensor', Color)
        else:
            self.pose_pub = rospy.Publisher(name + '/pose', Pose, queue_size=1)
            self.color_pub = rospy.Publisher(name + '/color_sensor', Color, queue_size=1)
        self.cmd_sub = rospy.Subscriber(name + '/cmd_vel', Twist, self._on_cmd, world, queue_size=1)
        self.services = [
            rospy.Service(name + '/set_pen', SetPen, lambda req: self.set_pen(world, req)),
            rospy.Service(name + '/teleport_absolute', TeleportAbsolute,
                          lambda req: self.teleport(world, 'absolute', req)),
            rospy.Service(name + '/teleport_relative', TeleportRelative,
                          lambda req: self.teleport(world, 'relative', req)),
        ]

    def _on_cmd(self, msg, world):
        # The step is read before the command is stored: a driver that ticked at the /clock of
        # step P answers while step_count >= P, so the stamp is never later than the arrival,
        # and never earlier than P (the pacer then lets the simulator reach the next tick).
        self.command(world, msg, world.step_count)

    def command(self, world, msg, step, tick=None):
        """Take a cmd_vel (``msg``, a geometry_msgs/Twist) that came at ``step``: from this
        turtle's cmd_vel topic, or from a robot_nodes' formation_msgs/TeamCommands (the same).
        ``tick``: the step of the tick it answers, with the world's ``pipeline`` (~pipelined):
        it then takes effect a fixed number of steps after that tick (pacing.Pipeline)."""
        vx, vy, w = msg.linear.x, msg.linear.y, msg.angular.z
        if not valid(vx, vy, w):
            rospy.logwarn_throttle(1.0, 'Ignoring cmd_vel for [%s] with a non-finite or absurd value '
                                   '(linear.x=%g, linear.y=%g, angular.z=%g)' % (self.name, vx, vy, w))
            return
        if tick is not None and world.pipeline is not None:
            limit = world.pipeline.add(self, (vx, vy, w), tick, step)
            if world.pacer is not None:
                world.pacer.commanded_until(self, limit)
            return
        self.cmd = (vx, vy, w, world.now())
        if world.pacer is not None:
            world.pacer.commanded(self, step)

    # -- service callbacks (rospy threads) ----------------------------------------------------
    def set_pen(self, world, req):
        def run():
            if not self.alive:
                raise rospy.ServiceException('turtle [%s] was killed' % self.name)
            self.pen_on = not req.off
            if req.off:
                return SetPenResponse()
            self.pen = (req.r, req.g, req.b)
            self.width = req.width if req.width != 0 else 1   # Qt's QPen default width
            self.last_dot = None
            return SetPenResponse()
        return world.handoff.call(run)

    def teleport(self, world, kind, req):
        args = (req.x, req.y, req.theta) if kind == 'absolute' else (req.linear, req.angular)
        if not valid(*args):
            rospy.logerr('Refusing teleport_%s of [%s] with a non-finite or absurd value %s'
                         % (kind, self.name, args))
            raise rospy.ServiceException('teleport arguments must be finite numbers')

        def run():
            if not self.alive:
                raise rospy.ServiceException('turtle [%s] was killed' % self.name)
            self.teleports.append((kind, args))
            return TeleportAbsoluteResponse() if kind == 'absolute' else TeleportRelativeResponse()
        return world.handoff.call(run)

    def close(self):
        """Withdraw every topic and service of this turtle."""
        self.alive = False
        self.cmd_sub.unregister()
        self.pose_pub.unregister()
        self.color_pub.unregister()
        for s in self.services:
            s.shutdown()
