#!/usr/bin/env python3
"""rostest: square.launch with a refused configuration, or an unknown simulator, ends by itself
within seconds and its output names the problem (no robot is left waiting for goals)."""
import os
import subprocess
import sys
import tempfile
import time
import unittest

import rospkg
import rospy
import rostest
import yaml

# the formation node's own refusal cases (formation_stabilization/test/bad_configs.py)
sys.path.insert(0, os.path.join(rospkg.RosPack().get_path('formation_stabilization'), 'test'))
from bad_configs import default_config  # noqa: E402

from formation_common.processes import free_port, holding_master, kill_all, started  # noqa: E402


# The whole launch from `roslaunch` to its end: a master, the parameters, six processes, the
# refusing node's start-up and fatal, then the stop of all. Measured on this 2-core machine
# beside other test suites (load average 17-28): 7.7-36 s, typically 12-18 s. A launch that
# does not stop by itself never ends; 120 s (over 3x the loaded machine's 36 s) tells the two apart.
LIMIT = 120.0
# A stopped launch's nodes are gone when roslaunch ends (it waits for them); a few seconds more
# for a process that was already exiting.
LEFT_GRACE = 5.0


def run_launch(case, args, limit=LIMIT):
    """Runs square.launch on a private master until it ends by itself; fails ``case`` if it
    is still running after ``limit`` wall seconds. Returns (output, seconds it took)."""
    uri = 'http://127.0.0.1:%d' % free_port()
    env = dict(os.environ, ROS_MASTER_URI=uri)
    t0 = time.monotonic()
    with tempfile.TemporaryFile('w+') as out:
        with started(['roslaunch', 'formation_stabilization', 'square.launch', 'real_time_factor:=5'] + args,
                     env=env, stdout=out, stderr=subprocess.STDOUT, stop_timeout=5.0) as p:
            try:
                p.wait(timeout=limit)
            except subprocess.TimeoutExpired:
                pass
        out.seek(0)
        text = out.read()
    took = time.monotonic() - t0
    left = left_behind(uri)
    case.assertLess(took, limit, 'the launch did not end by itself within %.0f s; its output ends with:\n%s'
                    % (limit, text[-3000:]))
    case.assertEqual(left, [], 'the ended launch left processes of its master running (killed now)')
    return text, took


def left_behind(uri, grace=LEFT_GRACE):
    """The command lines of the processes of the launch on ``uri`` still running ``grace`` s after
    it ended (an orphaned node: its roslaunch gone, it runs on for ever); they are killed."""
    deadline = time.monotonic() + grace
    while holding_master(uri) and time.monotonic() < deadline:
        time.sleep(0.2)
    left = holding_master(uri)
    names = []
    for pid, _ in sorted(left):
        try:
            with open('/proc/%d/cmdline' % pid, 'rb') as f:
                names.append(f.read().replace(b'\0', b' ').decode(errors='replace').strip())
        except OSError:
            pass
    kill_all(left)
    return names


class LaunchErrors(unittest.TestCase):
    def config(self, **changes):
        cfg = default_config()
        cfg.update(changes)
        f = tempfile.NamedTemporaryFile('w', suffix='.yaml', delete=False)
        yaml.safe_dump(cfg, f)
        f.close()
        return f.name

    def test_refused_config_stops_the_launch(self):
        out, took = run_launch(self, ['config:=' + self.config(h=2.0)])
        self.assertIn('~h: must be < 1', out)
        rospy.loginfo('bad h: launch ended after %.1f s' % took)

    def test_agents_not_matching_the_formations_stop_the_launch(self):
        out, took = run_launch(self, ['config:=' + self.config(agents=['turtle0', 'turtle1', 'turtle2'])])
        self.assertIn('~adjacency: has 4 rows, expected 3', out)
        rospy.loginfo('agents mismatch: launch ended after %.1f s' % took)

    def test_slots_closer_than_the_safety_distance_stop_the_launch(self):
        # the launch's safety (robot, the default) gives the formation node the filter's distance
        forms = dict(default_config()['formations'], line=[[0, 0], [0.3, 0.3], [2, 2], [3, 3]])
        out, took = run_launch(self, ['config:=' + self.config(formations=forms)])
        self.assertIn('~formations/line: the slots of turtle0 and turtle1 are 0.42 m apart, under the '
                      'safety distance 0.50 m', out)
        rospy.loginfo('crowded slots: launch ended after %.1f s' % took)

    def test_unknown_simulator_stops_the_launch(self):
        out, took = run_launch(self, ['sim:=gazebo'])
        self.assertIn('unknown sim:=gazebo', out)
        rospy.loginfo('unknown sim: launch ended after %.1f s' % took)


if __name__ == '__main__':
    rospy.init_node('launch_errors_check')
    rostest.rosrun('formation_bringup', 'launch_errors', LaunchErrors)
