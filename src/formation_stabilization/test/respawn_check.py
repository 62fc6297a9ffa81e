#!/usr/bin/env python3
"""rostest: kill -9 a controller, a pose_conv, the formation node and the simulator in turn,
each once the formation was reached; roslaunch respawns them and the square forms again."""
import os
import signal
import sys
import time
import unittest
import xmlrpc.client

import rosgraph
import rospy
import rostest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from e2e_check import wait_formation  # noqa: E402

VICTIMS = ['/turtle2/first_turn_then_move', '/turtle0/pose_conv', '/formation_stabilization', '/turtlesim']


def pid_of(node):
    master = rosgraph.Master('/respawn_check')
    uri = master.lookupNode(node)
    code, _, pid = xmlrpc.client.ServerProxy(uri).getPid('/respawn_check')
    if code != 1:
        raise RuntimeError('no pid for %s' % node)
    return pid


class Respawn(unittest.TestCase):
    def test_formation_survives_killed_nodes(self):
        wait_formation(self, 'square', 90.0)
        for node in VICTIMS:
            pid = pid_of(node)
            os.kill(pid, signal.SIGKILL)
            rospy.loginfo('killed %s (pid %d)' % (node, pid))
            deadline = time.monotonic() + 30.0
            while True:                      # respawned: a new pid answers under the same name
                try:
                    if pid_of(node) != pid:
                        break
                except Exception:
                    pass
                self.assertLess(time.monotonic(), deadline, '%s was not respawned' % node)
                time.sleep(0.2)
            rospy.loginfo('%s respawned' % node)
            took, touched = wait_formation(self, 'square', 90.0)
            self.assertEqual(touched, [])


if __name__ == '__main__':
    rospy.init_node('respawn_check')
    rostest.rosrun('formation_stabilization', 'respawn', Respawn)
