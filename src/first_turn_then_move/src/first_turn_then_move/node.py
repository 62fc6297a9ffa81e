"""ROS node wrapping first_turn_then_move.control: robot_pose + goal -> cmd_vel."""
import math
import sys
import threading
import time

import rospy
from geometry_msgs.msg import PoseStamped, Twist
from std_srvs.srv import SetBool, SetBoolResponse

from formation_common import estop
from formation_common.geometry import quaternion_yaw
from formation_common.tick import loop_publisher, run_ticks
from first_turn_then_move.control import FirstTurnThenMove
from first_turn_then_move.freshness import GOAL, POSE, Freshness, InputReport
from first_turn_then_move.params import check_params, frame_name

LOG_PERIOD = 5.0  # wall s between repeats of a throttled message (per object and kind)
# wall s an input must stay stale, its publisher still there, before it is a warning: at 20x
# real time a process starved for 50 ms lets the 1 s timeout pass, and at shutdown roslaunch
# stops the nodes one after the other (measured: stale warnings in a healthy make demo)
STALE_GRACE = 1.0


class FirstTurnThenMoveNode(object):
    """Feeds the latest fresh pose and goal to the controller at a fixed ROS-time rate.

    ``topics``: the names of robot_pose, goal and cmd_vel (relative by default: resolved in the
    node's namespace, remappable); ``service``: the name of set_enabled. formation_stabilization's
    one-process ``robot_nodes`` node gives each agent's object fully resolved names
    (``/turtle2/goal``, ``/turtle2/first_turn_then_move/set_enabled``) and a ``label`` naming
    the agent. tick() is called by the owner's loop (run_ticks). ``local_pose``: the robot pose
    comes from a pose_conv in this process, which calls on_pose itself (robot_nodes): no
    subscription to robot_pose then. ``on_command``: a callable(v, w) that gets every command
    too, in this process (robot_nodes hands it to the robot's safety filter without a hop).
    ``ignore_goals_from``: a callable giving the names of nodes whose goal messages are not taken
    from the goal topic (robot_nodes' goal lockstep, formation_bringup.goal_lock, hands the
    formation node's goals over itself, through on_goal; any other node's goal is taken as ever).
    """

    def __init__(self, controller, frame_id, timeout, workspace=None, topics=None,
                 service='~set_enabled', label='first_turn_then_move', local_pose=False, on_command=None,
                 ignore_goals_from=None):
        names = dict(robot_pose='robot_pose', goal='goal', cmd_vel='cmd_vel')
        names.update(topics or {})
        self.controller = controller
        self.frame_id = frame_name(frame_id)
        self.workspace = workspace
        self.label = label
        self.lock = threading.Lock()
        self.fresh = Freshness(timeout)
        self.report = InputReport(timeout, LOG_PERIOD, STALE_GRACE)
        self._next_warn = {}
        self.pub = loop_publisher(names['cmd_vel'], Twist)
        self.estop = estop.listener()   # the lab's emergency stop (latched /emergency_stop)
        self.ignore_goals_from = ignore_goals_from
        self.subs = {GOAL: rospy.Subscriber(names['goal'], PoseStamped, self.on_goal_msg, queue_size=1)}
        if not local_pose:
            self.subs[POSE] = rospy.Subscriber(names['robot_pose'], PoseStamped, self.on_pose, queue_size=1)
        self.enabled = True
        self.on_command = on_command
        self.service = rospy.Service(service, SetBool, self.on_set_enabled)

    def _warn_throttled(self, key, text):
        # rospy's logwarn_throttle throttles per line of code, so in one process hosting many
        # agents one agent's warning would hide the others': throttled here per object.
        now = time.monotonic()
        if now >= self._next_warn.get(key, 0.0):
            self._next_warn[key] = now + LOG_PERIOD
            rospy.logwarn('%s: %s' % (self.label, text))

    def on_set_enabled(self, req):
        """Pauses (publishes nothing, so that a person or another node may drive the robot) or
        resumes the controller."""
        with self.lock:
            self.enabled = bool(req.data)
            self.controller.reset()
        rospy.loginfo('%s: %s' % (self.label, 'resumed' if req.data else 'paused: cmd_vel left to others'))
        return SetBoolResponse(True, 'enabled' if req.data else 'paused')

    def _accept(self, kind, msg):
        if frame_name(msg.header.frame_id) != self.frame_id:
            self._warn_throttled(kind + ' frame', 'ignoring %s in frame %r (expected %r)'
                                 % (kind, msg.header.frame_id, self.frame_id))
            return False
        p = msg.pose.position
        if not (math.isfinite(p.x) and math.isfinite(p.y)):
            self._warn_throttled(kind + ' nan', 'ignoring %s with non-finite position (%r, %r)'
                                 % (kind, p.x, p.y))
            return False
        ws = self.workspace
        if kind == GOAL and ws is not None and not (ws[0] <= p.x <= ws[2] and ws[1] <= p.y <= ws[3]):
            self._warn_throttled('workspace', 'ignoring a goal outside the workspace %s: (%.3f, %.3f)'
                                 % (list(ws), p.x, p.y))
            return False
        return True

    def on_pose(self, msg):
        if not self._accept(POSE, msg):
            return
        o = msg.pose.orientation
        yaw = quaternion_yaw(o.x, o.y, o.z, o.w)
        if yaw is None:
            self._warn_throttled('quaternion', 'ignoring pose with a non-finite or zero quaternion')
            return
        with self.lock:
            self.fresh.update(POSE, (msg.pose.position.x, msg.pose.position.y, yaw),
                              msg.header.stamp.to_sec(), rospy.Time.now().to_sec())

    def on_goal_msg(self, msg):
        """A goal from the goal topic (not one of ``ignore_goals_from``'s nodes')."""
        if self.ignore_goals_from is not None:
            sender = (getattr(msg, '_connection_header', None) or {}).get('callerid')
            if sender is not None and sender in self.ignore_goals_from():
                return
        self.on_goal(msg)

    def on_goal(self, msg):
        # The goal's orientation carries no meaning (identity by contract): not checked.
        if not self._accept(GOAL, msg):
            return
        with self.lock:
            self.fresh.update(GOAL, (msg.pose.position.x, msg.pose.position.y),
                              msg.header.stamp.to_sec(), rospy.Time.now().to_sec())

    def time_jumped(self):
        with self.lock:
            self.fresh.clear()
            self.controller.reset()
        rospy.logwarn('%s: ROS time moved backwards; dropped the stored pose and goal, waiting '
                      'for fresh ones' % self.label)

    def tick(self):
        """Compute and publish one command (zero unless both inputs are fresh)."""
        now = rospy.Time.now().to_sec()
        with self.lock:
            if not self.enabled:
                return
            values, states, jumped = self.fresh.states(now)
            if values is None:
                self.controller.reset()
                v = w = 0.0
            else:
                mode = self.controller.mode
                (x, y, yaw), (gx, gy) = values[POSE], values[GOAL]
                v, w = self.controller.step(x, y, yaw, gx, gy)
                if self.controller.mode != mode:
                    rospy.logdebug('%s: %s -> %s' % (self.label, mode, self.controller.mode))
        if jumped:
            rospy.logwarn('%s: ROS time moved backwards; dropped the stored pose and goal, '
                          'waiting for fresh ones' % self.label)
        if not rospy.is_shutdown():   # inputs stopping at shutdown are no news
            connected = {kind: sub.get_num_connections() > 0 for kind, sub in self.subs.items()}
            for level, text in self.report.report(states, connected, time.monotonic()):
                (rospy.logwarn if level == 'warn' else rospy.loginfo)('%s: %s' % (self.label, text))
        self.publish(v, w)

    def publish(self, v=0.0, w=0.0):
        if estop.halted(self.estop):   # the lab's emergency stop (zero until released), or shutdown
            v = w = 0.0
        cmd = Twist()
        cmd.linear.x, cmd.angular.z = v, w
        self.pub.publish(cmd)
        if self.on_command is not None:
            self.on_command(v, w)


def read_params():
    """Read and check the private params; logfatal each problem and exit(1) on any."""
    values, problems, warnings = check_params(lambda name, default: rospy.get_param('~' + name, default))
    if problems:
        for name, reason in problems:
            rospy.logfatal('first_turn_then_move: bad parameter %s: %s' % (name, reason))
        sys.exit(1)
    for text in warnings:
        rospy.logwarn('first_turn_then_move: ' + text)
    return values


def main():
    """Run the first_turn_then_move node (one per turtle, in the turtle's namespace).

    Subscribes ``robot_pose`` and ``goal`` (geometry_msgs/PoseStamped, frame ``~frame_id``);
    publishes ``cmd_vel`` (geometry_msgs/Twist) at ``~rate`` Hz of ROS time. Turns in place
    towards the goal, then drives to it; zero velocity when the pose or the goal is missing or
    older than ``~timeout``, and once more at shutdown. Service ``~set_enabled``
    (std_srvs/SetBool): false pauses the controller (it publishes nothing until resumed).

    Private parameters (defaults):
      ~rate (20.0 Hz), ~timeout (1.0 s), ~frame_id ('world'),
      ~max_linear (0.5 m/s), ~max_angular (1.5 rad/s),
      ~linear_gain (3.0 1/s), ~angular_gain (4.0 1/s),
      ~angle_tolerance (0.05 rad), ~reorient_angle (0.35 rad),
      ~goal_tolerance (0.01 m), ~goal_margin (0.005 m),
      ~workspace (none; [xmin, ymin, xmax, ymax]: a goal outside it is ignored, so the robot
      stops when its goal goes stale rather than drive out of the arena).
    """
    rospy.init_node('first_turn_then_move')
    params, rate_hz, timeout, frame_id, workspace = read_params()
    node = FirstTurnThenMoveNode(FirstTurnThenMove(**params), frame_id, timeout, workspace)
    # Client shutdown hooks run before rospy closes its connections, so this still goes out.
    rospy.on_shutdown(node.publish)
    rospy.loginfo('first_turn_then_move: %s at %.1f Hz, caps %.2f m/s %.2f rad/s, frame %s'
                  % (rospy.get_namespace(), rate_hz, params['max_linear'],
                     params['max_angular'], frame_id))
    run_ticks([node], rate_hz)
