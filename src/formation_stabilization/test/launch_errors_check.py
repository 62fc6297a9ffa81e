#!/usr/bin/env python3
"""rostest: square.launch with a refused configuration, or an unknown simulator, ends by itself
within seconds and its output names the problem (no robot is left waiting for goals)."""
import os
import subprocess
import sys
import tempfile
import time
import unittest

import rospy
import rostest
import yaml

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from bad_configs import default_config  # noqa: E402

from formation_stabilization.launching import free_port  # noqa: E402


def run_launch(args, limit=45.0):
    env = dict(os.environ, ROS_MASTER_URI='http://127.0.0.1:%d' % free_port())
    t0 = time.monotonic()
    p = subprocess.run(['roslaunch', 'formation_stabilization', 'square.launch', 'real_time_factor:=5'] + args,
                       env=env, capture_output=True, text=True, timeout=limit)
    return p.stdout + p.stderr, time.monotonic() - t0


class LaunchErrors(unittest.TestCase):
    def config(self, **changes):
        cfg = default_config()
        cfg.update(changes)
        f = tempfile.NamedTemporaryFile('w', suffix='.yaml', delete=False)
        yaml.safe_dump(cfg, f)
        f.close()
        return f.name

    def test_refused_config_stops_the_launch(self):
        out, took = run_launch(['config:=' + self.config(h=2.0)])
        self.assertIn('~h: must be < 1', out)
        rospy.loginfo('bad h: launch ended after %.1f s' % took)

    def test_agents_not_matching_the_formations_stop_the_launch(self):
        out, _ = run_launch(['config:=' + self.config(agents=['turtle0', 'turtle1', 'turtle2'])])
        self.assertIn('~adjacency: has 4 rows, expected 3', out)

    def test_unknown_simulator_stops_the_launch(self):
        out, _ = run_launch(['sim:=gazebo'])
        self.assertIn('unknown sim:=gazebo', out)


if __name__ == '__main__':
    rospy.init_node('launch_errors_check')
    rostest.rosrun('formation_stabilization', 'launch_errors', LaunchErrors)
