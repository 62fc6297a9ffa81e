"""The spawn_agents node: puts every configured agent into the simulator at a seeded random pose.

It works with any turtlesim-compatible simulator (headless_turtlesim or the real turtlesim): it
removes turtlesim's default ``turtle1`` and calls ``spawn`` once per agent, then exits.

Private parameters:
    ~agents          list of names (required; the launch files pass the formation config's)
    ~seed            int, random seed of the spawn poses (0)
    ~margin          float, distance kept from the walls, m (1.0)
    ~min_separation  float, minimum distance between two spawned turtles, m (1.0)
    ~timeout         float, wall seconds to wait for the simulator's services (30.0)
"""
import sys

import rospy
from turtlesim.srv import Kill, Spawn

from formation_stabilization.launching import spawn_poses


def main():
    """Spawns the agents and exits (0 on success)."""
    rospy.init_node('spawn_agents')
    agents = rospy.get_param('~agents', None)
    if not isinstance(agents, list) or not agents or not all(isinstance(a, str) for a in agents):
        rospy.logfatal('spawn_agents: ~agents must be a non-empty list of names, got %r' % (agents,))
        sys.exit(1)
    seed = rospy.get_param('~seed', 0)
    if not isinstance(seed, int) or isinstance(seed, bool):
        rospy.logfatal('spawn_agents: ~seed must be an integer, got %r' % (seed,))
        sys.exit(1)
    timeout = float(rospy.get_param('~timeout', 30.0))
    try:
        rospy.wait_for_service('spawn', timeout=timeout)
        rospy.wait_for_service('kill', timeout=timeout)
    except rospy.ROSException:
        rospy.logfatal('spawn_agents: no simulator: services spawn and kill not offered within %.0f s' % timeout)
        sys.exit(1)
    spawn, kill = rospy.ServiceProxy('spawn', Spawn), rospy.ServiceProxy('kill', Kill)
    try:
        kill('turtle1')            # turtlesim's default turtle (absent when the simulator was told ~spawn)
    except rospy.ServiceException:
        pass
    poses = spawn_poses(len(agents), seed, margin=float(rospy.get_param('~margin', 1.0)),
                        min_separation=float(rospy.get_param('~min_separation', 1.0)))
    for name, (x, y, theta) in zip(agents, poses):
        try:
            spawn(x, y, theta, name)
        except rospy.ServiceException as e:
            rospy.logerr('spawn_agents: could not spawn %s: %s' % (name, e))
            sys.exit(1)
        rospy.loginfo('spawned %s at x=%.3f y=%.3f theta=%.3f' % (name, x, y, theta))
