"""ROS node wrapping first_turn_then_move.control: robot_pose + goal -> cmd_vel."""
import math
import sys
import threading

import rospy
from geometry_msgs.msg import PoseStamped, Twist
from std_srvs.srv import SetBool, SetBoolResponse

from first_turn_then_move.control import (DEFAULTS, FirstTurnThenMove, quaternion_yaw,
                                          validate_params)
from first_turn_then_move.freshness import GOAL, POSE, Freshness

LOG_PERIOD = 5.0  # s between repeats of a throttled message


def _frame(name):
    # tf2 drops a leading slash from frame names; accept both spellings.
    return name.lstrip('/')


class FirstTurnThenMoveNode(object):
    """Feeds the latest fresh pose and goal to the controller at a fixed ROS-time rate."""

    def __init__(self, controller, frame_id, timeout, workspace=None):
        self.controller = controller
        self.frame_id = _frame(frame_id)
        self.workspace = workspace
        self.lock = threading.Lock()
        self.fresh = Freshness(timeout)
        self.pub = rospy.Publisher('cmd_vel', Twist, queue_size=1)
        self.subs = [rospy.Subscriber('robot_pose', PoseStamped, self.on_pose, queue_size=1),
                     rospy.Subscriber('goal', PoseStamped, self.on_goal, queue_size=1)]
        self.enabled = True
        rospy.Service('~set_enabled', SetBool, self.on_set_enabled)

    def on_set_enabled(self, req):
        """Pauses (publishes nothing, so that a person or another node may drive the robot) or
        resumes the controller."""
        with self.lock:
            self.enabled = bool(req.data)
            self.controller.reset()
        rospy.loginfo('first_turn_then_move: %s' % ('resumed' if req.data else 'paused: cmd_vel left to others'))
        return SetBoolResponse(True, 'enabled' if req.data else 'paused')

    def _accept(self, kind, msg):
        if _frame(msg.header.frame_id) != self.frame_id:
            rospy.logwarn_throttle(LOG_PERIOD, 'first_turn_then_move: ignoring %s in frame %r '
                                   '(expected %r)' % (kind, msg.header.frame_id, self.frame_id))
            return False
        p = msg.pose.position
        if not (math.isfinite(p.x) and math.isfinite(p.y)):
            rospy.logwarn_throttle(LOG_PERIOD, 'first_turn_then_move: ignoring %s with '
                                   'non-finite position (%r, %r)' % (kind, p.x, p.y))
            return False
        ws = self.workspace
        if kind == GOAL and ws is not None and not (ws[0] <= p.x <= ws[2] and ws[1] <= p.y <= ws[3]):
            rospy.logwarn_throttle(LOG_PERIOD, 'first_turn_then_move: ignoring a goal outside the '
                                   'workspace %s: (%.3f, %.3f)' % (list(ws), p.x, p.y))
            return False
        return True

    def on_pose(self, msg):
        if not self._accept(POSE, msg):
            return
        o = msg.pose.orientation
        yaw = quaternion_yaw(o.x, o.y, o.z, o.w)
        if yaw is None:
            rospy.logwarn_throttle(LOG_PERIOD, 'first_turn_then_move: ignoring pose with a '
                                   'non-finite or zero quaternion')
            return
        with self.lock:
            self.fresh.update(POSE, (msg.pose.position.x, msg.pose.position.y, yaw),
                              msg.header.stamp.to_sec(), rospy.Time.now().to_sec())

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
        rospy.logwarn('first_turn_then_move: ROS time moved backwards; dropped the stored pose '
                      'and goal, waiting for fresh ones')

    def tick(self):
        """Compute and publish one command (zero unless both inputs are fresh)."""
        now = rospy.Time.now().to_sec()
        with self.lock:
            if not self.enabled:
                return
            values, problems, jumped = self.fresh.check(now)
            if values is None:
                self.controller.reset()
                v = w = 0.0
            else:
                mode = self.controller.mode
                (x, y, yaw), (gx, gy) = values[POSE], values[GOAL]
                v, w = self.controller.step(x, y, yaw, gx, gy)
                if self.controller.mode != mode:
                    rospy.logdebug('first_turn_then_move: %s -> %s' % (mode, self.controller.mode))
        if jumped:
            rospy.logwarn('first_turn_then_move: ROS time moved backwards; dropped the stored '
                          'pose and goal, waiting for fresh ones')
        elif problems:
            rospy.logwarn_throttle(LOG_PERIOD, 'first_turn_then_move: zero velocity: %s'
                                   % ', '.join(problems))
        self.publish(v, w)

    def publish(self, v=0.0, w=0.0):
        cmd = Twist()
        cmd.linear.x, cmd.angular.z = v, w
        self.pub.publish(cmd)


def read_params():
    """Read and check the private params; logfatal each problem and exit(1) on any."""
    params = {name: rospy.get_param('~' + name, default) for name, default in DEFAULTS.items()}
    rate = rospy.get_param('~rate', 20.0)
    timeout = rospy.get_param('~timeout', 1.0)
    frame_id = rospy.get_param('~frame_id', 'world')
    problems = validate_params(params)
    for name, value in (('rate', rate), ('timeout', timeout)):
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            problems.append((name, 'must be a number, got %r' % (value,)))
        elif not (math.isfinite(value) and value > 0):
            problems.append((name, 'must be finite and > 0, got %r' % (value,)))
    if not isinstance(frame_id, str) or not _frame(frame_id):
        problems.append(('frame_id', 'must be a non-empty frame name, got %r' % (frame_id,)))
    workspace = rospy.get_param('~workspace', None)
    if workspace is not None:
        ok = (isinstance(workspace, list) and len(workspace) == 4
              and all(isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) for v in workspace)
              and workspace[0] < workspace[2] and workspace[1] < workspace[3])
        if not ok:
            problems.append(('workspace', 'must be [xmin, ymin, xmax, ymax] with finite numbers, '
                             'xmin < xmax and ymin < ymax, got %r' % (workspace,)))
    if problems:
        for name, reason in problems:
            rospy.logfatal('first_turn_then_move: bad parameter ~%s: %s' % (name, reason))
        sys.exit(1)
    if params['angular_gain'] / rate >= 2.0:
        rospy.logwarn('first_turn_then_move: ~angular_gain / ~rate = %.2f >= 2: the sampled '
                      'heading loop overshoots and may oscillate' % (params['angular_gain'] / rate))
    return params, float(rate), float(timeout), frame_id, workspace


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
    rate = rospy.Rate(rate_hz)
    while not rospy.is_shutdown():
        node.tick()
        try:
            rate.sleep()
        except rospy.ROSTimeMovedBackwardsException:
            node.time_jumped()
        except rospy.ROSInterruptException:
            break
