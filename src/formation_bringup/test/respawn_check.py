#!/usr/bin/env python3
"""rostest: kill -9 a controller, a pose_conv, the formation node and the simulator in turn,
each once the formation was reached; roslaunch respawns them and the square forms again. After
the simulator's restart every agent, turtle1 (the simulator's own turtle) too, is back where it
was when the simulator died."""
import os
import signal
import sys
import threading
import time
import unittest
import xmlrpc.client

import rosgraph
import rospy
import rostest
from turtlesim.msg import Pose

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from e2e_check import wait_formation  # noqa: E402
from formation_testbed.spawn_agents import at_default_pose  # noqa: E402

VICTIMS = ['/turtle2/first_turn_then_move', '/turtle0/pose_conv', '/formation_stabilization', '/turtlesim']
SIMULATOR = '/turtlesim'
# Which simulator a pose comes from is told by the publisher of its connection (the node's
# XML-RPC URI: a new process registers at another), not by a pause in the poses: that once took
# a 0.1 s gap for the restart, and the simulator's pacing holds a step 0.25 s wall (creep) when a
# controller is late, so a stall could pass for a restart and both poses come from one process.
# m: spawn_agents puts each turtle at the last pose it heard of, which can be one simulator step
# (8 mm at most) before the last one this test heard of.
RESTORE_TOL = 0.02
RESTORE_LIMIT = 30.0  # wall seconds for every agent to be back after the restart


def pid_of(node):
    master = rosgraph.Master('/respawn_check')
    uri = master.lookupNode(node)
    code, _, pid = xmlrpc.client.ServerProxy(uri).getPid('/respawn_check')
    if code != 1:
        raise RuntimeError('no pid for %s' % node)
    return pid


def kill_and_await_respawn(test, node, timeout):
    """SIGKILL to ``node``'s process, then wait (``test`` fails after ``timeout`` wall s) until
    roslaunch has respawned it: a new pid answers under the same name."""
    pid = pid_of(node)
    os.kill(pid, signal.SIGKILL)
    rospy.loginfo('killed %s (pid %d)' % (node, pid))
    deadline = time.monotonic() + timeout
    while True:
        try:
            if pid_of(node) != pid:
                break
        except Exception:   # not registered again yet, or its old URI no longer answers
            pass
        test.assertLess(time.monotonic(), deadline, '%s was not respawned' % node)
        time.sleep(0.2)
    rospy.loginfo('%s respawned' % node)


def release_emergency_stop(test, timeout=30.0):
    """A killed pose_conv is a silent localization: the emergency stop trips (and stays) if the
    respawn takes longer than its pose_timeout. Release it, as the operator would, once the
    respawned node publishes again (a release is refused while a robot is silent)."""
    from std_msgs.msg import Bool
    from std_srvs.srv import SetBool
    try:
        stopped = rospy.wait_for_message('/emergency_stop', Bool, timeout=5.0).data
    except rospy.ROSException:
        stopped = False
    if not stopped:
        return
    release = rospy.ServiceProxy('/set_emergency_stop', SetBool)
    deadline = time.monotonic() + timeout
    while True:
        r = release(False)
        if r.success:
            rospy.loginfo('emergency stop released')
            return
        test.assertLess(time.monotonic(), deadline, 'the emergency stop could not be released: %s' % r.message)
        time.sleep(0.5)


class Poses:
    """Each agent's last pose from the simulator at the URI given to ``mark()`` (the one about
    to be killed) and its first from a simulator at another URI (the restarted one), turtlesim's
    default pose excepted (a restarted simulator's own turtle1, before spawn_agents moves it)."""

    def __init__(self, agents):
        self.lock = threading.Lock()
        self.old = None                        # the killed simulator's URI, once marked
        self.latest = {}                       # each agent's latest pose and its publisher's URI
        self.before, self.after = {}, {}
        self.subs = {a: rospy.Subscriber('/%s/pose' % a, Pose, self._on_pose, a) for a in agents}

    def _publisher(self, msg, name):
        """The URI of the node that published ``msg`` (None: its connection is gone): rospy gives
        each message its connection's header, and each connection its publisher's URI."""
        header = getattr(msg, '_connection_header', None)
        for c in self.subs[name].impl.connections:     # replaced, not changed, on a new connection
            if c.header is header:
                return c.endpoint_id
        return None

    def _on_pose(self, msg, name):
        uri = self._publisher(msg, name)
        with self.lock:
            self.latest[name] = ((msg.x, msg.y), uri)
            if self.old is None or name in self.after:
                return
            if uri == self.old:
                self.before[name] = (msg.x, msg.y)        # the dead simulator's last word, so far
            elif uri is not None and name in self.before and not at_default_pose(msg.x, msg.y, msg.theta):
                self.after[name] = (msg.x, msg.y)

    def mark(self, uri):
        """Starts watching for a restart of the simulator at ``uri``: call just before killing it.
        Returns the agents last heard of from it."""
        with self.lock:
            self.old = uri
            self.before = {a: p for a, (p, u) in self.latest.items() if u == uri}
            self.after = {}
            return sorted(self.before)

    def restored(self):
        """{agent: (pose before, pose after)} of the agents seen on both sides of the restart."""
        with self.lock:
            return {a: (self.before[a], self.after[a]) for a in self.after}


class Respawn(unittest.TestCase):
    def test_formation_survives_killed_nodes(self):
        wait_formation(self, 'square', 90.0)
        agents = rospy.get_param('/formation_stabilization/agents')
        self.assertIn('turtle1', agents)   # turtlesim's own turtle is one of them: checked too
        # respawn:=true: spawn_agents watches every agent's robot_pose, to put it back after a restart
        subs = dict(rosgraph.Master('/respawn_check').getSystemState()[1])
        self.assertEqual([a for a in agents if '/spawn_agents' not in subs.get('/%s/robot_pose' % a, [])], [],
                         'spawn_agents does not watch these robot_pose')
        poses = Poses(agents)
        for node in VICTIMS:
            if node == SIMULATOR:
                self.assertEqual(poses.mark(rosgraph.Master('/respawn_check').lookupNode(node)), sorted(agents))
            kill_and_await_respawn(self, node, 30.0)
            release_emergency_stop(self)
            if node == SIMULATOR:
                self.check_restored(poses, agents)
            took, touched = wait_formation(self, 'square', 90.0)
            self.assertEqual(touched, [])

    def check_restored(self, poses, agents):
        """Each agent's first pose from the restarted simulator is its last from the dead one."""
        deadline = time.monotonic() + RESTORE_LIMIT
        while True:
            back = poses.restored()
            if len(back) == len(agents):
                break
            # (a restarted simulator at the dead one's URI, port and all, would end here too)
            self.assertLess(time.monotonic(), deadline, 'after the restart no pose (but the default one) '
                            'from the new simulator for %s' % ', '.join(sorted(set(agents) - set(back))))
            time.sleep(0.1)
        for name in agents:
            rospy.loginfo('%s: (%.3f, %.3f) before the restart, (%.3f, %.3f) after'
                          % ((name,) + back[name][0] + back[name][1]))
        moved = ['%s: (%.3f, %.3f) -> (%.3f, %.3f)' % ((name,) + back[name][0] + back[name][1])
                 for name in agents
                 if max(abs(a - b) for a, b in zip(*back[name])) > RESTORE_TOL]
        self.assertEqual(moved, [], 'not put back where they were')


if __name__ == '__main__':
    rospy.init_node('respawn_check')
    rostest.rosrun('formation_bringup', 'respawn', Respawn)
