"""The formation_stabilization node: every agent's robot_pose in, equation (1) goals out.

Private parameters (a YAML file loaded into the node, see config/default.yaml):
    ~agents            list of agent names, in the order of the matrices' rows (required)
    ~adjacency         n x n weights a_ij >= 0, a_ii = 0 (required)
    ~formations        map name -> n x 2 coordinates Z* (required)
    ~formation         name of the active formation (required)
    ~h                 relaxation rate, 0 < h < 1 (0.25)
    ~theta             formation rotation, radians, counter-clockwise (0.0)
    ~rate              goal updates per second, ROS time (10.0)
    ~reached_tolerance shape error (m) under which, held for 1 s, the formation is reached (0.1)
    ~stale_timeout     seconds without a pose after which an agent counts as silent (2.0)
    ~frame_id          frame of robot_pose and goal (world)
    ~workspace         [xmin, ymin, xmax, ymax] of the arena (none): a pose outside it is ignored
                       (a localization fault), a goal outside it is clamped into it

Per agent (names relative to the node's namespace): subscribes <agent>/robot_pose
(geometry_msgs/PoseStamped), publishes <agent>/goal (geometry_msgs/PoseStamped).
Publishes ~shape_error (std_msgs/Float64). Services ~set_formation, ~set_rotation.
Sets ~started_at (ROS time of the first update with every agent's pose) and ~reached_in
(seconds from then, or from the last formation change, to the formation held within tolerance).
"""
import math
import sys
import threading
import time

import numpy as np
import rospy
from geometry_msgs.msg import PoseStamped
from std_msgs.msg import Float64

from formation_stabilization import algorithm, config
from formation_stabilization.srv import (SetFormation, SetFormationResponse, SetRotation,
                                         SetRotationResponse)

DIM = 2  # the node works in the plane; a pose's z is ignored


class FormationNode:
    """Holds the latest pose of every agent and publishes the goals of equation (1)."""

    def __init__(self, cfg):
        self.cfg = cfg
        self.lock = threading.Lock()
        n = cfg.n
        self.positions = np.zeros((n, DIM))
        self.stamps = [None] * n          # ROS time of each agent's latest pose
        # CSR for a large sparse graph, a dense array otherwise (algorithm.use_sparse's rule):
        # every step then costs O(edges), and a 10,000-agent ring needs 0.5 MB, not 800 MB.
        self.a = algorithm.preferred(cfg.adjacency)
        self._select(cfg.formation, cfg.formations[cfg.formation], cfg.theta)
        self.goal_pubs = [rospy.Publisher('%s/goal' % name, PoseStamped, queue_size=1) for name in cfg.agents]
        self.error_pub = rospy.Publisher('~shape_error', Float64, queue_size=1)
        self.subs = [rospy.Subscriber('%s/robot_pose' % name, PoseStamped, self._on_pose, i, queue_size=1)
                     for i, name in enumerate(cfg.agents)]
        rospy.Service('~set_formation', SetFormation, self._on_set_formation)
        rospy.Service('~set_rotation', SetRotation, self._on_set_rotation)
        self.last_tick = None
        self.last_progress = 0.0
        self.holding = False   # goals are being published (to log the stop once)

    # --- state changes (under the lock) ---------------------------------------------------
    def _select(self, name, z, theta):
        self.formation_name = name
        self.z = z
        self.theta = theta
        self.r = algorithm.rotation_2d(theta)
        self.b = algorithm.b_matrix(self.a, z)
        self.started = None               # ROS time the current formation was asked for
        self.below_since = None
        self.reached = False

    def _on_pose(self, msg, i):
        p = msg.pose.position
        name = self.cfg.agents[i]
        if not (math.isfinite(p.x) and math.isfinite(p.y)):
            rospy.logwarn_throttle(5.0, 'ignoring %s/robot_pose with a non-finite position (%r, %r)' % (name, p.x, p.y))
            return
        ws = self.cfg.workspace
        if ws is not None and not (ws[0] <= p.x <= ws[2] and ws[1] <= p.y <= ws[3]):
            rospy.logwarn_throttle(5.0, 'ignoring %s/robot_pose (%.3f, %.3f): outside the workspace %s'
                                   % (name, p.x, p.y, list(ws)))
            return
        if msg.header.frame_id != self.cfg.frame_id:
            rospy.logwarn_throttle(5.0, 'ignoring %s/robot_pose in frame %r: expected %r'
                                   % (name, msg.header.frame_id, self.cfg.frame_id))
            return
        stamp = msg.header.stamp if not msg.header.stamp.is_zero() else rospy.Time.now()
        with self.lock:
            last = self.stamps[i]
            if last is not None and stamp < last:
                rospy.logwarn_throttle(5.0, '%s/robot_pose stamp went backwards (%.3f -> %.3f s): taking the newer message'
                                       % (name, last.to_sec(), stamp.to_sec()))
            self.positions[i] = (p.x, p.y)
            self.stamps[i] = stamp

    def _on_set_formation(self, req):
        n = self.cfg.n
        try:
            if req.name:
                if req.name not in self.cfg.formations:
                    raise config.ConfigError('name', 'unknown formation %r (known: %s)'
                                             % (req.name, ', '.join(sorted(self.cfg.formations))))
                name, z = req.name, self.cfg.formations[req.name]
            else:
                name, z = 'custom', config.flat_formation(req.positions, n, DIM)
        except config.ConfigError as e:
            why = str(e).lstrip('~')   # a request field, not a parameter
            rospy.logwarn('set_formation refused: %s' % why)
            return SetFormationResponse(False, why)
        with self.lock:
            self._select(name, z, self.theta)
        rospy.set_param('~formation', name)
        rospy.loginfo("formation set to '%s'" % name)
        return SetFormationResponse(True, "formation '%s' active" % name)

    def _on_set_rotation(self, req):
        try:
            theta = config.number('theta', req.theta)
        except config.ConfigError as e:
            why = str(e).lstrip('~')
            rospy.logwarn('set_rotation refused: %s' % why)
            return SetRotationResponse(False, why)
        with self.lock:
            self._select(self.formation_name, self.z, theta)
        rospy.set_param('~theta', theta)
        rospy.loginfo('formation rotated to %.4f rad (%.1f deg)' % (theta, math.degrees(theta)))
        return SetRotationResponse(True, 'rotation %.6f rad active' % theta)

    # --- the periodic update ----------------------------------------------------------------
    def tick(self):
        now = rospy.Time.now()
        with self.lock:
            if self.last_tick is not None and now < self.last_tick:
                rospy.logwarn('ROS time moved backwards (%.3f -> %.3f s): forgetting every pose'
                              % (self.last_tick.to_sec(), now.to_sec()))
                self.stamps = [None] * self.cfg.n
                self.started = None
            self.last_tick = now
            missing = [self.cfg.agents[i] for i, s in enumerate(self.stamps) if s is None]
            if missing:
                rospy.loginfo_throttle(5.0, 'waiting for robot_pose from: %s' % ', '.join(missing))
                return
            stale = [(self.cfg.agents[i], (now - s).to_sec()) for i, s in enumerate(self.stamps)
                     if (now - s).to_sec() > self.cfg.stale_timeout]
            if stale:
                if self.holding:
                    rospy.logwarn('no robot_pose for more than %.1f s from: %s; goals stopped'
                                  % (self.cfg.stale_timeout, ', '.join('%s (%.1f s)' % s for s in stale)))
                    self.holding = False
                rospy.logwarn_throttle(5.0, 'goals stopped: silent agents %s' % ', '.join(s[0] for s in stale))
                return
            self.holding = True
            p = self.positions.copy()
            goals = algorithm.update(p, self.a, self.b, self.cfg.h, self.r)
            if self.cfg.workspace is not None:
                goals = self._clamp(goals)
            err = algorithm.shape_error(p, self.z, self.r)
            if self.started is None:
                self.started = now
                rospy.set_param('~started_at', now.to_sec())   # for benchmarks and tests
            self._track_reached(now, err)
            name = self.formation_name
        for i, pub in enumerate(self.goal_pubs):
            msg = PoseStamped()
            msg.header.stamp = now
            msg.header.frame_id = self.cfg.frame_id
            msg.pose.position.x, msg.pose.position.y = goals[i]
            msg.pose.orientation.w = 1.0
            pub.publish(msg)
        self.error_pub.publish(Float64(err))
        if time.monotonic() - self.last_progress >= 1.0:  # about once a second of wall time
            self.last_progress = time.monotonic()
            rospy.loginfo("formation '%s': shape error %.3f m at t=%.1f s" % (name, err, now.to_sec()))

    def _clamp(self, goals):
        xmin, ymin, xmax, ymax = self.cfg.workspace
        clamped = goals.copy()
        clamped[:, 0] = clamped[:, 0].clip(xmin, xmax)
        clamped[:, 1] = clamped[:, 1].clip(ymin, ymax)
        moved = [self.cfg.agents[i] for i in np.flatnonzero((clamped != goals).any(axis=1))]
        if moved:
            rospy.logwarn_throttle(5.0, 'goals of %s lie outside the workspace %s: clamped (the formation does '
                                   'not fit there)' % (', '.join(moved), list(self.cfg.workspace)))
        return clamped

    def _track_reached(self, now, err):
        if err >= self.cfg.reached_tolerance:
            self.below_since = None
            return
        if self.below_since is None:
            self.below_since = now
        if not self.reached and (now - self.below_since).to_sec() >= 1.0:
            self.reached = True
            rospy.set_param('~reached_in', (self.below_since - self.started).to_sec())
            rospy.loginfo("formation '%s' reached in %.1f s (shape error %.3f m)"
                          % (self.formation_name, (self.below_since - self.started).to_sec(), err))


def read_config():
    """The node's private parameters, validated; logs fatal and exits non-zero when refused."""
    params = rospy.get_param('~', {})
    known = set(config.REQUIRED) | set(config.DEFAULTS)
    for key in sorted(set(params) - known):
        rospy.logwarn('unknown parameter ~%s ignored' % key)
    try:
        cfg = config.from_params(params, dim=DIM)
    except config.ConfigError as e:
        rospy.logfatal('formation_stabilization refuses its configuration: %s' % e)
        sys.exit(1)
    return cfg


def main():
    """Runs the node until shutdown."""
    rospy.init_node('formation_stabilization')
    cfg = read_config()
    for name in cfg.anchors:
        rospy.loginfo('agent %s has no neighbours: it holds its position and anchors the formation' % name)
    rho = algorithm.contraction(cfg.adjacency, cfg.h)
    best = algorithm.optimal_h(cfg.adjacency)
    rospy.loginfo("formation_stabilization: %d agents, formation '%s', h=%g (contraction %.3f per step; "
                  "%s), theta=%g, %g Hz"
                  % (cfg.n, cfg.formation, cfg.h, rho, best.describe(), cfg.theta, cfg.rate))
    node = FormationNode(cfg)
    rospy.loginfo('adjacency: %d edges, %s' % (algorithm.edge_count(node.a), 'sparse (CSR)'
                                              if algorithm.is_sparse(node.a) else 'dense'))
    rate = rospy.Rate(cfg.rate)
    while not rospy.is_shutdown():
        node.tick()
        try:
            rate.sleep()
        except rospy.ROSTimeMovedBackwardsException:
            continue
        except rospy.ROSInterruptException:
            break
