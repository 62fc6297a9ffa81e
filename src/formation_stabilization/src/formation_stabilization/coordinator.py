"""The formation_coordinator node (distributed mode, named formation_stabilization there): owns
the formation switches and reports progress. It computes no goals: the formation_agent nodes do.

Private parameters: the formation node's (config/default.yaml; validated by the same
config.from_params, with the same refusals): ~agents, ~adjacency, ~formations, ~formation, ~h,
~theta, ~rate (status updates per second here), ~reached_tolerance, ~stale_timeout, ~frame_id,
~workspace (poses outside are ignored).

Publishes ~active_formation (formation_msgs/ActiveFormation, latched): the formation
every agent follows (name, theta, Z*, change counter), at start-up and on every change.
Services ~set_formation, ~set_rotation (as the central node's: a bad request gets success false
and the reason), and ~set_paused (std_srvs/SetBool) with the latched ~paused (std_msgs/Bool)
that every agent follows: true holds each robot where it is, false lets the agents go on. Monitoring only: subscribes <agent>/robot_pose of every agent (or, with ~robot_poses, that
one formation_msgs/TeamPoses, as the central node) and publishes
~shape_error (std_msgs/Float64, while every pose is fresh) and ~status
(formation_msgs/FormationStatus, latched; on every change and once a second of ROS
time), as the central node does. Like it, it sets no parameter at run time.
"""
import threading
import time

import rospy
from formation_common.throttle import every
from std_msgs.msg import Float64

from formation_stabilization import algorithm, config, node_common
from formation_stabilization.monitor import Monitor
from formation_stabilization.pause import Hold
from formation_msgs.msg import ActiveFormation, FormationStatus

DIM = 2
STATUS_PERIOD = 1.0   # s of ROS time between two status messages when nothing changes


class Coordinator:
    def __init__(self, cfg):
        self.cfg = cfg
        self.lock = threading.Lock()
        self.monitor = Monitor(cfg.agents, cfg.reached_tolerance, cfg.stale_timeout)
        self.name, self.z, self.theta = cfg.formation, cfg.formations[cfg.formation], cfg.theta
        self.asked = rospy.Time.now()
        self.monitor.select(self.z, self.theta, counted=False)
        self.active_pub = rospy.Publisher('~active_formation', ActiveFormation, queue_size=1, latch=True)
        self.status_pub = rospy.Publisher('~status', FormationStatus, queue_size=1, latch=True)
        self.error_pub = rospy.Publisher('~shape_error', Float64, queue_size=1)
        self.subs = node_common.subscribe_robot_poses(cfg, self._take)
        self.last_status = None
        self.last_tick = None
        self.silent = []
        self._publish_active()
        node_common.advertise_formation_services(
            cfg, DIM, lambda: (self.name, self.z, self.theta), self._select,
            followers=' (the agents follow %s)' % self.active_pub.resolved_name)
        # the agents hold their own positions: here only the state, relayed on ~paused
        self.hold = Hold()
        node_common.advertise_pause(self.hold, self.lock, dict)

    def _publish_active(self):
        msg = ActiveFormation()
        msg.header.stamp = self.asked
        msg.header.frame_id = self.cfg.frame_id
        msg.formation, msg.theta, msg.change = self.name, self.theta, self.monitor.change
        msg.agents = list(self.cfg.agents)
        msg.positions = [float(v) for v in self.z.reshape(-1)]
        self.active_pub.publish(msg)

    def _take(self, i, x, y, frame_id, stamp):
        why = config.pose_problem(x, y, frame_id, self.cfg.frame_id, self.cfg.workspace)
        if why is not None:
            every(5.0, (id(self), 'pose', i, why[0]), rospy.logwarn,
                  'ignoring %s/robot_pose: %s' % (self.cfg.agents[i], why[1]))
            return
        stamp = stamp if not stamp.is_zero() else rospy.Time.now()
        with self.lock:
            self.monitor.pose(i, x, y, stamp.to_sec(), time.monotonic())

    def _select(self, name, z, theta):
        with self.lock:
            self.name, self.z, self.theta = name, z, theta
            self.asked = rospy.Time.now()
            self.monitor.select(z, theta)
            self._publish_active()
            self._publish_status(self.asked)

    def _publish_status(self, now):
        m = self.monitor
        msg = node_common.status_message(
            now, self.cfg.frame_id, self.name, self.theta, self.z, self.cfg.agents, m.error,
            rospy.Time.from_sec(m.started) if m.started is not None else None,
            rospy.Time.from_sec(m.reached_at) if m.reached else None, m.change,
            m.waiting(), m.silent(now.to_sec(), time.monotonic()), self.cfg.workspace)
        self.status_pub.publish(msg)
        self.last_status = now

    def tick(self):
        now = rospy.Time.now()
        with self.lock:
            m = self.monitor
            if self.last_tick is not None and now < self.last_tick:
                rospy.logwarn('ROS time moved backwards (%.3f -> %.3f s): forgetting every pose'
                              % (self.last_tick.to_sec(), now.to_sec()))
                m.forget()
                self.last_status = None     # a status at once, stamped with the new time
            self.last_tick = now
            wall = time.monotonic()
            events = m.step(now.to_sec(), wall)
            silent = m.silent(now.to_sec(), wall)
            changed = bool(events) or silent != self.silent
            if silent != self.silent and silent:
                rospy.logwarn('no robot_pose for more than %.1f s from: %s (the agents sensing them stop)'
                              % (self.cfg.stale_timeout, ', '.join(silent)))
            self.silent = silent
            if 'reached' in events:
                rospy.loginfo("formation '%s' reached in %.1f s (shape error %.3f m)"
                              % (self.name, m.reached_at - m.started, m.error))
            if 'left' in events:
                rospy.loginfo("formation '%s' left: shape error %.3f m" % (self.name, m.error))
            fresh = not m.waiting() and not silent
            err = m.error
            if changed or self.last_status is None or (now - self.last_status).to_sec() >= STATUS_PERIOD:
                self._publish_status(now)
        if fresh:
            self.error_pub.publish(Float64(err))
            every(5.0, (id(self), 'shape', self.name), rospy.loginfo, "formation '%s': shape error %.3f m" % (self.name, err))


def read_config():
    """The formation node's parameters, validated as it does; fatal when refused."""
    return node_common.read_private_config(config.KNOWN, lambda p: config.from_params(p, dim=DIM),
                                           'formation_coordinator')


def main():
    """Runs the coordinator until shutdown."""
    rospy.init_node('formation_coordinator')
    cfg = read_config()
    rospy.loginfo("formation_coordinator: %d agents, formation '%s', theta=%g; goals come from each agent's "
                  "formation_agent (contraction %.3f per step at h=%g when they update together)"
                  % (cfg.n, cfg.formation, cfg.theta, algorithm.contraction(cfg.adjacency, cfg.h), cfg.h))
    node = Coordinator(cfg)
    node_common.spin_ticks(node.tick, cfg.rate)
