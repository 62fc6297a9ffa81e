"""The formation_agent node: one robot's own goal of equation (1), from its own and its
neighbours' robot_pose only (distributed mode: one per robot, in the robot's namespace).

Private parameters (formation_stabilization.distributed.agent_params cuts them out of a
formation config; launch_agents and robot.launch pass them):
    ~agent          this agent's name (default: the last part of the node's namespace)
    ~neighbours     {name: weight a_ij > 0}: the agents it senses, its row of A (required; {}
                    makes it an anchor that holds its position)
    ~h              relaxation rate, 0 < h < 1 (0.25)
    ~rate           goal updates per second, ROS time (10.0)
    ~jitter         each period is 1/rate times a uniform factor in [1 - jitter, 1 + jitter],
                    0 <= jitter < 1 (0.0): the agents then update at their own pace
    ~seed           seed of that jitter (none: a different pace every run)
    ~stale_timeout  seconds without a pose after which a neighbour (or the agent itself) is
                    silent (of ROS time and of wall time both: formation_common.silence): no
                    goal is published and the silent one is named (2.0)
    ~frame_id       frame of robot_pose and goal (world)
    ~workspace      [xmin, ymin, xmax, ymax] (none): poses outside are ignored, a goal is clamped
                    to 0.45 m inside it (config.WALL_MARGIN)

Subscribes robot_pose (its own), ../<neighbour>/robot_pose for each neighbour (the agents are
sibling namespaces: /turtle1/robot_pose beside /turtle0), both geometry_msgs/PoseStamped, and
active_formation (formation_msgs/ActiveFormation, latched: remapped by the launch files
to the coordinator's /formation_stabilization/active_formation), and paused (std_msgs/Bool,
latched: the coordinator's ~paused, remapped the same way; true: the goal is where the robot was
when the pause came, from its own pose alone, until false). Publishes goal
(geometry_msgs/PoseStamped). Nothing else: the agent knows nobody beyond its neighbours.
"""
import threading
import time

import numpy as np
import rosgraph.names
import rospy
from geometry_msgs.msg import PoseStamped
from std_msgs.msg import Bool
from formation_common.tick import loop_publisher
from formation_common.throttle import every

from formation_stabilization import config, distributed, node_common
from formation_msgs.msg import ActiveFormation


class AgentNode:
    """Subscriptions, the latest data (distributed.Agent) and the jittered update loop."""

    def __init__(self, cfg):
        self.cfg = cfg
        self.agent = distributed.Agent(cfg)
        self.lock = threading.Lock()
        self.rng = np.random.default_rng(cfg.seed)
        self.goal_pub = loop_publisher('goal', PoseStamped)
        parent = rosgraph.names.namespace(rospy.get_namespace().rstrip('/') or '/')
        self.topics = {cfg.name: 'robot_pose'}
        for j in cfg.neighbours:
            self.topics[j] = rosgraph.names.ns_join(parent, j + '/robot_pose')
        self.subs = [rospy.Subscriber(t, PoseStamped, self._on_pose, who, queue_size=1)
                     for who, t in sorted(self.topics.items())]
        rospy.Subscriber('active_formation', ActiveFormation, self._on_formation, queue_size=1)
        rospy.Subscriber('paused', Bool, self._on_paused, queue_size=1)
        self.holding = False      # goals are being published (to log a stop once)
        self.last = None          # ROS time of the previous update

    def _on_pose(self, msg, who):
        p = msg.pose.position
        why = config.pose_problem(p.x, p.y, msg.header.frame_id, self.cfg.frame_id, self.cfg.workspace)
        if why is not None:
            every(5.0, (self.cfg.name, 'pose', who, why[0]), rospy.logwarn, 'ignoring %s robot_pose: %s' % (who, why[1]))
            return
        stamp = (msg.header.stamp if not msg.header.stamp.is_zero() else rospy.Time.now()).to_sec()
        with self.lock:
            last = self.agent.pose(who, p.x, p.y, stamp, time.monotonic())
        if last is not None:
            every(5.0, (self.cfg.name, 'backwards', who), rospy.logwarn,
                  '%s robot_pose stamp went backwards (%.3f -> %.3f s): taking the newer message' % (who, last, stamp))

    def _on_formation(self, msg):
        with self.lock:
            why = self.agent.follow(msg.formation, msg.theta, msg.agents, msg.positions, msg.change)
        if why is not None:
            rospy.logwarn('%s: ignoring formation %r: %s' % (self.cfg.name, msg.formation, why))
            return
        rospy.loginfo("%s: following formation '%s' (theta %.4f rad, change %d)"
                      % (self.cfg.name, msg.formation, msg.theta, msg.change))

    def _on_paused(self, msg):
        with self.lock:
            was = self.agent.hold.paused
            self.agent.set_paused(msg.data)
        if was != msg.data:
            rospy.loginfo('%s: %s' % (self.cfg.name, 'paused: held where it is' if msg.data
                                      else 'resumed: goals of equation (1)'))

    def tick(self):
        now = rospy.Time.now()
        t, wall = now.to_sec(), time.monotonic()
        with self.lock:
            if self.last is not None and now < self.last:
                rospy.logwarn('ROS time moved backwards (%.3f -> %.3f s): forgetting every pose'
                              % (self.last.to_sec(), t))
                self.agent.forget()
            self.last = now
            if self.agent.hold.paused:
                goal, _ = self.agent.goal(t, wall)
                if goal is None:
                    every(5.0, (self.cfg.name, 'paused'), rospy.logwarn,
                          '%s: paused, and no fresh robot_pose of its own: no goal' % self.cfg.name)
                else:
                    self._publish(now, goal)
                return
            if self.agent.b is None:
                every(5.0, (self.cfg.name, 'formation'), rospy.loginfo, '%s: waiting for the active formation on %s'
                      % (self.cfg.name, rospy.resolve_name('active_formation')))
                return
            waiting = self.agent.waiting()
            silent = self.agent.silent(t, wall)
            goal, clamped = self.agent.goal(t, wall)
        if waiting:
            every(5.0, (self.cfg.name, 'waiting'), rospy.loginfo,
                  '%s: waiting for robot_pose from: %s' % (self.cfg.name, ', '.join(waiting)))
            return
        if silent:
            what = ', '.join('%s (%.1f s)' % s for s in silent)
            if self.holding:
                rospy.logwarn('%s: no robot_pose for more than %.1f s from: %s; goal stopped'
                              % (self.cfg.name, self.cfg.stale_timeout, what))
                self.holding = False
            every(5.0, (self.cfg.name, 'silent'), rospy.logwarn, '%s: goal stopped: silent %s' % (self.cfg.name, what))
            return
        if not self.holding:
            rospy.loginfo('%s: publishing goals (neighbours %s)' % (self.cfg.name, ', '.join(sorted(self.cfg.neighbours))
                                                                     or 'none: an anchor'))
            self.holding = True
        if clamped:
            every(5.0, (self.cfg.name, 'clamped'), rospy.logwarn,
                  config.clamp_warning('%s: goal' % self.cfg.name, self.cfg.workspace))
        self._publish(now, goal)

    def _publish(self, now, goal):
        msg = PoseStamped()
        msg.header.stamp = now
        msg.header.frame_id = self.cfg.frame_id
        msg.pose.position.x, msg.pose.position.y = goal
        msg.pose.orientation.w = 1.0
        self.goal_pub.publish(msg)


KNOWN = ('agent', 'neighbours') + tuple(distributed.DEFAULTS)


def read_config():
    """The agent's private parameters, validated; logs fatal and exits 1 when refused."""
    ns = rospy.get_namespace().strip('/')
    default_name = ns.split('/')[-1] if ns else ''
    return node_common.read_private_config(
        KNOWN, lambda p: distributed.agent_config(p.get('agent', default_name), p), 'formation_agent')


def main():
    """Runs the agent until shutdown."""
    rospy.init_node('formation_agent')
    cfg = read_config()
    node = AgentNode(cfg)
    rospy.loginfo('formation_agent %s: neighbours %s, h=%g, %g Hz, jitter %g'
                  % (cfg.name, ', '.join('%s (%.3g)' % kv for kv in sorted(cfg.neighbours.items())) or 'none (anchor)',
                     cfg.h, cfg.rate, cfg.jitter))
    while not rospy.is_shutdown():
        node.tick()
        try:
            rospy.sleep(node.agent.next_period(node.rng))
        except rospy.ROSTimeMovedBackwardsException:
            continue
        except rospy.ROSInterruptException:
            break
