#!/usr/bin/env python3
"""rostest: Ctrl-C on a recording roslaunch: every process of the launch (roslaunch, the master,
every node, the nested agents launch and its nodes) stops within seconds, and the bag is complete
(no .active file, indexed, every recorded topic present, rosbag check passes)."""
import os
import signal
import subprocess
import tempfile
import time
import unittest

import rosbag
import rospy
import rostest

from formation_common.processes import alive, free_port, kill_all, launch_processes, run, started

STOP_LIMIT = 15.0   # seconds from SIGINT until the last process of the launch is gone
# The launch runs at real time, as a user's does by default. At 10x (as this test once ran) its
# own simulator keeps a core busy until it exits, and the stop is a chain run one after another
# (the nodes, then the nested agents roslaunch, rosout, the master, roslaunch itself): with a
# neighbour test on the other core that chain took up to 12.5 s here, against 4-8 s at 1x.


def wait_started(env, timeout):
    """Waits (rostopic blocks on the latched status) until the formation node of the launch on
    env's master has every agent's pose; False after ``timeout`` s."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:   # rostopic fails at once while the master is not up yet
        try:
            if run(['rostopic', 'echo', '-n', '1', '--filter', 'not m.started.is_zero()',
                    '/formation_stabilization/status'], env=env, timeout=deadline - time.monotonic(),
                   stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL).returncode == 0:
                return True
        except subprocess.TimeoutExpired:
            return False
        time.sleep(0.5)
    return False


def _cmdline(pid):
    try:
        with open('/proc/%d/cmdline' % pid, 'rb') as f:
            args = f.read().split(b'\0')
    except OSError:
        return str(pid)
    names = [a.decode() for a in args if a.startswith(b'__name:=')]
    return ' '.join([os.path.basename(args[1 if args[0].endswith(b'python3') else 0].decode())] + names)


class Recording(unittest.TestCase):
    def test_sigint_leaves_a_complete_bag(self):
        tmp = tempfile.mkdtemp(prefix='recording-')
        bag = os.path.join(tmp, 'square.bag')
        env = dict(os.environ, ROS_MASTER_URI='http://127.0.0.1:%d' % free_port(), ROS_LOG_DIR=tmp)
        procs = set()
        try:
            # every way out stops the launch and all it started (started's stop_tree)
            with started(['roslaunch', 'formation_stabilization', 'square.launch', 'record:=true', 'bag:=' + bag,
                          'real_time_factor:=1', 'seed:=2'], env=env, stdout=subprocess.DEVNULL,
                         stderr=subprocess.DEVNULL) as launch:
                deadline = time.monotonic() + 60
                self.assertTrue(wait_started(env, 60), 'the formation node did not start')   # goals flowing
                while not os.path.exists(bag + '.active'):
                    self.assertLess(time.monotonic(), deadline, 'the recording did not start')
                    self.assertIsNone(launch.poll(), 'roslaunch ended early')
                    time.sleep(0.2)
                time.sleep(2.0)
                procs |= launch_processes(launch.pid)    # roslaunch, the master, every node
                names = {p: _cmdline(p[0]) for p in procs}
                self.assertGreater(len(procs), 10, 'the launch should have its master and every node: %s'
                                   % sorted(names.values()))
                t0 = time.monotonic()
                os.killpg(launch.pid, signal.SIGINT)       # what Ctrl-C in the terminal does
                stopped = {}                               # process -> seconds after SIGINT
                while len(stopped) < len(procs) and time.monotonic() - t0 < STOP_LIMIT:
                    launch.poll()                          # reap roslaunch when it ends
                    now = time.monotonic() - t0
                    for p in procs - alive(procs) - set(stopped):
                        stopped[p] = now
                    time.sleep(0.05)
                left = procs - set(stopped)
                timeline = '\n'.join('%5.1f s  %s' % (t, names[p]) for p, t in sorted(stopped.items(), key=lambda kv: kv[1]))
                self.assertEqual(left, set(), 'processes left %.0f s after SIGINT: %s\nstopped:\n%s'
                                 % (STOP_LIMIT, [names[p] for p in left], timeline))
                rospy.loginfo('all %d processes stopped %.1f s after SIGINT:\n%s' % (len(procs), max(stopped.values()), timeline))
        finally:
            kill_all(procs)      # a node its roslaunch left behind is no longer in its tree
        self.assertFalse(os.path.exists(bag + '.active'), 'the bag was left unfinished (.active)')
        with rosbag.Bag(bag) as b:                   # raises on an unindexed bag
            topics = b.get_type_and_topic_info().topics
        for kind in ('pose', 'robot_pose', 'goal', 'cmd_vel'):
            self.assertGreater(topics.get('/turtle0/' + kind, (None, 0))[1], 0, 'no /turtle0/%s in the bag' % kind)
        self.assertIn('/formation_stabilization/shape_error', topics)
        self.assertNotIn('/clock', topics)
        self.assertNotIn('/rosout', topics)
        self.assertEqual(run(['rosbag', 'check', bag], timeout=120.0, capture_output=True).returncode, 0)


if __name__ == '__main__':
    rospy.init_node('recording_check')
    rostest.rosrun('rosbag_tests', 'recording', Recording)
