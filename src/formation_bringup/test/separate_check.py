#!/usr/bin/env python3
"""rostest (separate.test): one `roslaunch formation_bringup robot.launch` process per robot,
each with its own ROS_NAMESPACE and given only its row of the config (agent_params), on the
test's master: the robots form the square, then the line after set_formation; each robot's
formation_agent is a process of its own robot's roslaunch, none of another's."""
import contextlib
import os
import subprocess
import sys
import time
import unittest

import rospy
import rostest
import yaml

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from e2e_check import wait_formation  # noqa: E402
from respawn_check import pid_of  # noqa: E402
from formation_stabilization import config, distributed  # noqa: E402
from formation_common.processes import launch_processes, started  # noqa: E402
from formation_msgs.srv import SetFormation  # noqa: E402

FS = '/formation_stabilization'
SETUP, FORM = 120.0, 240.0   # wall s: the waits; separate.test's time-limit (660 s) is above their sum


class Separate(unittest.TestCase):
    def setUp(self):
        deadline = time.monotonic() + SETUP
        while not rospy.has_param(FS + '/agents'):
            self.assertLess(time.monotonic(), deadline, 'no coordinator parameters')
            time.sleep(0.2)
        params = {k: rospy.get_param(FS + '/' + k) for k in ('agents', 'adjacency', 'formations', 'formation')}
        rows = distributed.agent_params(config.from_params(params, dim=2))
        self.robots = {}
        stack = contextlib.ExitStack()      # every robot's launch stopped however the test ends
        self.addCleanup(stack.close)
        for name, row in rows.items():
            env = dict(os.environ, ROS_NAMESPACE='/' + name)
            args = ['roslaunch', '--disable-title', 'formation_bringup', 'robot.launch',
                    'neighbours:=%s' % yaml.safe_dump(row['neighbours'], default_flow_style=True).strip(),
                    'h:=%s' % row['h'], 'rate:=%s' % row['rate'], 'jitter:=0.3']
            self.robots[name] = stack.enter_context(started(args, env=env, stop_timeout=10.0,
                                                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))

    def test_robots_in_their_own_launches_form_square_then_line(self):
        wait_formation(self, 'square', FORM)
        for name, proc in self.robots.items():
            pid = pid_of('/%s/formation_agent' % name)
            own = {p for p, _ in launch_processes(proc.pid)}
            self.assertIn(pid, own, '%s/formation_agent is not a node of its own roslaunch' % name)
            for other, oproc in self.robots.items():
                if other != name:
                    self.assertNotIn(pid, {p for p, _ in launch_processes(oproc.pid)})
        switch = rospy.ServiceProxy(FS + '/set_formation', SetFormation)
        switch.wait_for_service(timeout=30.0)
        self.assertTrue(switch(name='line', positions=[]).success)
        wait_formation(self, 'line', FORM)


if __name__ == '__main__':
    rospy.init_node('separate_check')
    rostest.rosrun('formation_bringup', 'separate', Separate)
