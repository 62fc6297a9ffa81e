"""The formation_markers node: the formation's state as a visualization_msgs/MarkerArray for rviz.

Draws what formation_stabilization.markers builds (its docstring lists the namespaces and ids):
the world's walls, each agent's slot in the current formation (rotated, centred on the agents'
centroid: where the formation would settle), each goal, the sensing graph's edges (arrows for
one-way edges), each robot's heading and name and, with ``~safety_distance`` > 0, its safety
circle. An agent without a fresh robot_pose has its markers deleted (DELETE of its keys); at
shutdown every marker is deleted. The formation and rotation come from the formation node's
latched status; until one arrives, from its parameters.

The formation config (agents, adjacency, formations, formation, theta, stale_timeout, frame_id,
workspace) is the formation node's own: read from its parameters on the parameter server (the
launch files load the config there, once) and checked as that node checks them.

Private parameters (defaults):
    ~formation_node    name of the formation node, whose parameters hold the config
                       (formation_stabilization, resolved in this node's namespace)
    ~rate              marker updates per second, ROS time (5.0)
    ~stale_timeout     s without a robot_pose (or goal) after which an agent's markers (its
                       goal) are deleted (the config's stale_timeout, 2.0)
    ~safety_distance   m between robot centres kept by the safety filter: circles of radius
                       safety_distance / 2 around every robot; 0 draws none (0.0)
    ~workspace         [xmin, ymin, xmax, ymax] of the walls (the config's workspace, else
                       required: the launch files set the arena)
    ~frame_id          frame of robot_pose, goal and the markers (the config's, world)

Subscribes (relative names): <agent>/robot_pose and <agent>/goal (geometry_msgs/PoseStamped),
<formation_node>/status (formation_msgs/FormationStatus). Publishes ~markers
(visualization_msgs/MarkerArray) at ~rate.
"""
import math
import sys
import threading
import time

import numpy as np
import rospy
from geometry_msgs.msg import Point, PoseStamped
from std_msgs.msg import ColorRGBA
from visualization_msgs.msg import Marker, MarkerArray

from formation_common import params as checks
from formation_common.geometry import quaternion_yaw
from formation_common.throttle import every
from formation_stabilization import config, markers, node_common
from formation_msgs.msg import FormationStatus

LOG_PERIOD = 5.0
DRAIN_TIMEOUT = 1.0   # wall s the shutdown DELETEALL may wait for the writer threads
TYPES = {markers.ARROW: Marker.ARROW, markers.CYLINDER: Marker.CYLINDER, markers.SPHERE: Marker.SPHERE,
         markers.LINE_STRIP: Marker.LINE_STRIP, markers.TEXT: Marker.TEXT_VIEW_FACING}


def to_marker(shape, frame_id, stamp):
    """The visualization_msgs/Marker of a markers.Shape (action ADD, which also modifies)."""
    m = Marker()
    m.header.frame_id = frame_id
    m.header.stamp = stamp
    m.ns, m.id, m.type, m.action = shape.ns, shape.id, TYPES[shape.kind], Marker.ADD
    m.pose.position.x, m.pose.position.y, m.pose.position.z = shape.position
    m.pose.orientation.z = math.sin(0.5 * shape.yaw)
    m.pose.orientation.w = math.cos(0.5 * shape.yaw)
    m.scale.x, m.scale.y, m.scale.z = shape.scale
    m.color = ColorRGBA(*shape.color)
    m.points = [Point(*p) for p in shape.points]
    m.text = shape.text
    return m


def delete_marker(key, frame_id, stamp):
    m = Marker()
    m.header.frame_id = frame_id
    m.header.stamp = stamp
    m.ns, m.id = key
    m.action = Marker.DELETE
    m.pose.orientation.w = 1.0
    return m


class MarkersNode:
    """Latest pose and goal of every agent, the formation's state; one MarkerArray per tick."""

    def __init__(self, cfg, opts, status_topic):
        self.cfg = cfg
        self.opts = opts
        self.agents = cfg.agents
        n = cfg.n
        self.index = {a: i for i, a in enumerate(self.agents)}
        self.edges = markers.graph_edges(cfg.adjacency)
        self.lock = threading.Lock()
        self.poses = np.zeros((n, 3))
        self.pose_t = [None] * n
        self.goals = np.zeros((n, 2))
        self.goal_t = [None] * n
        self.z = cfg.formations[cfg.formation]
        self.theta = cfg.theta
        self.last_tick = None
        self.stopped = False              # under pub_lock: no tick publishes after stop's DELETEALL
        self.pub_lock = threading.Lock()
        self.tracker = markers.Tracker()
        self.pub = rospy.Publisher('~markers', MarkerArray, queue_size=2)
        self.subs = [rospy.Subscriber(status_topic, FormationStatus, self.on_status, queue_size=5)]
        for i, a in enumerate(self.agents):
            self.subs.append(rospy.Subscriber('%s/robot_pose' % a, PoseStamped, self.on_pose, i, queue_size=1))
            self.subs.append(rospy.Subscriber('%s/goal' % a, PoseStamped, self.on_goal, i, queue_size=1))

    def _usable(self, msg, what, i):
        p = msg.pose.position
        if msg.header.frame_id.lstrip('/') != self.opts['frame_id'] \
                or not (math.isfinite(p.x) and math.isfinite(p.y)):
            every(LOG_PERIOD, (id(self), what, i), rospy.logwarn, 'formation_markers: ignoring a %s/%s '
                  'in frame %r or with a non-finite position' % (self.agents[i], what, msg.header.frame_id))
            return False
        return True

    def on_pose(self, msg, i):
        o = msg.pose.orientation
        yaw = quaternion_yaw(o.x, o.y, o.z, o.w)
        if not self._usable(msg, 'robot_pose', i):
            return
        with self.lock:
            self.poses[i] = (msg.pose.position.x, msg.pose.position.y, 0.0 if yaw is None else yaw)
            self.pose_t[i] = rospy.Time.now().to_sec()

    def on_goal(self, msg, i):
        if not self._usable(msg, 'goal', i):
            return
        with self.lock:
            self.goals[i] = (msg.pose.position.x, msg.pose.position.y)
            self.goal_t[i] = rospy.Time.now().to_sec()

    def on_status(self, msg):
        """Takes the formation and rotation of a status about exactly the configured agents."""
        n = len(msg.agents)
        if sorted(msg.agents) != sorted(self.agents) or len(msg.positions) != 2 * n \
                or not math.isfinite(msg.theta) or not all(math.isfinite(v) for v in msg.positions):
            every(LOG_PERIOD, (id(self), 'status'), rospy.logwarn,
                  'formation_markers: ignoring a status about agents %s with %d positions and theta %r (configured: '
                  '%s)' % (list(msg.agents), len(msg.positions), msg.theta, self.agents))
            return
        rows = np.asarray(msg.positions, dtype=float).reshape(n, 2)
        z = np.empty_like(rows)
        for k, a in enumerate(msg.agents):
            z[self.index[a]] = rows[k]
        with self.lock:
            self.z, self.theta = z, float(msg.theta)

    def tick(self):
        now_t = rospy.Time.now()
        now = now_t.to_sec()
        timeout = self.opts['stale_timeout']
        with self.lock:
            if self.last_tick is not None and now < self.last_tick:
                rospy.logwarn('formation_markers: ROS time moved backwards: forgetting every pose and goal')
                self.pose_t = [None] * len(self.agents)
                self.goal_t = [None] * len(self.agents)
            self.last_tick = now
            present = [t is not None and now - t <= timeout for t in self.pose_t]
            fresh_goal = [t is not None and now - t <= timeout for t in self.goal_t]
            goals = np.where(np.array(fresh_goal)[:, None], self.goals, np.nan)
            shapes = markers.build(self.agents, self.poses.copy(), present, self.z, self.theta, goals,
                                   self.edges, self.opts['workspace'], self.opts['safety_distance'] / 2.0)
        frame = self.opts['frame_id']
        with self.pub_lock:
            if self.stopped:
                return
            out = MarkerArray()
            out.markers = [delete_marker(k, frame, now_t) for k in self.tracker.update(shapes)]
            out.markers += [to_marker(s, frame, now_t) for s in shapes]
            self.pub.publish(out)

    def stop(self):
        """Deletes every marker this node drew (rviz keeps markers without a lifetime)."""
        with self.pub_lock:
            self.stopped = True
            self.tracker.clear()
            m = Marker(action=Marker.DELETEALL)
            m.header.frame_id = self.opts['frame_id']
            m.header.stamp = rospy.Time.now()
            m.pose.orientation.w = 1.0
            self.pub.publish(MarkerArray(markers=[m]))
        # rospy closes every connection right after the shutdown hooks: the DELETEALL waits in each
        # subscriber's writer queue, and on a loaded machine the writer thread ran too late and the
        # scene stayed (markers.test failed so in CI). Give the writers up to a second to take it.
        drain(self.pub, DRAIN_TIMEOUT)


def drain(pub, timeout):
    """Waits until every subscriber's writer thread of ``pub`` has taken its queued messages
    (rospy's QueuedConnection), ``timeout`` wall s at most."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if not any(getattr(c, '_queue', None) for c in list(pub.impl.connections)):
            time.sleep(0.05)      # taken: let the writer finish its write
            return
        time.sleep(0.01)


def _number(problems, name, value, low, strict):
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value) \
            or (value <= low if strict else value < low):
        problems.append((name, 'must be a finite number %s %g, got %r' % ('>' if strict else '>=', low, value)))
        return None
    return float(value)


def read_params():
    """The formation node's config and this node's own parameters, checked: logfatal naming
    each bad one, then exit 1. Returns (config, options, the formation node's resolved name)."""
    node = rospy.get_param('~formation_node', 'formation_stabilization')
    if not isinstance(node, str) or not node.strip('/'):
        rospy.logfatal('formation_markers: bad parameter ~formation_node: must be a node name, got %r' % (node,))
        sys.exit(1)
    node = rospy.resolve_name(node)
    params = rospy.get_param(node, None)
    if not isinstance(params, dict):
        rospy.logfatal('formation_markers: bad parameter ~formation_node: no formation config under %s '
                       '(the formation node\'s parameters)' % node)
        sys.exit(1)
    try:
        cfg = config.from_params(params, dim=2)
    except config.ConfigError as e:
        rospy.logfatal('formation_markers: bad formation config %s/%s: %s' % (node, e.param, e.reason))
        sys.exit(1)
    problems = []
    opts = {'rate': _number(problems, 'rate', rospy.get_param('~rate', 5.0), 0.0, True),
            'stale_timeout': _number(problems, 'stale_timeout',
                                     rospy.get_param('~stale_timeout', cfg.stale_timeout), 0.0, True),
            'safety_distance': _number(problems, 'safety_distance',
                                       rospy.get_param('~safety_distance', 0.0), 0.0, False)}
    ws = rospy.get_param('~workspace', list(cfg.workspace) if cfg.workspace else None)
    reason = ('required: the arena [xmin, ymin, xmax, ymax], m (neither ~workspace nor the formation '
              'node\'s workspace is set)' if ws is None else checks.workspace(ws))
    if reason:
        problems.append(('workspace', reason))
    opts['workspace'] = ws
    frame_id = rospy.get_param('~frame_id', cfg.frame_id)
    if not isinstance(frame_id, str) or not frame_id.lstrip('/'):
        problems.append(('frame_id', 'must be a non-empty frame name, got %r' % (frame_id,)))
    else:
        opts['frame_id'] = frame_id.lstrip('/')
    if problems:
        for name, reason in problems:
            rospy.logfatal('formation_markers: bad parameter ~%s: %s' % (name, reason))
        sys.exit(1)
    return cfg, opts, node


def main():
    """Runs the formation_markers node until shutdown (see the module docstring)."""
    rospy.init_node('formation_markers')
    cfg, opts, formation_node = read_params()
    node = MarkersNode(cfg, opts, formation_node + '/status')
    rospy.on_shutdown(node.stop)
    rospy.loginfo('formation_markers: %d agents, %d graph edges, %s on %s at %.0f Hz'
                  % (cfg.n, len(node.edges), 'safety circles %.2f m' % (opts['safety_distance'] / 2)
                     if opts['safety_distance'] > 0 else 'no safety circles', node.pub.resolved_name,
                     opts['rate']))
    node_common.spin_ticks(node.tick, opts['rate'])
