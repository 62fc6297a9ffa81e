#!/usr/bin/env python3
"""rostest: Ctrl-C on a recording roslaunch: every process stops within seconds and the bag is
complete (no .active file, indexed, every recorded topic present, rosbag check passes)."""
import os
import signal
import subprocess
import tempfile
import time
import unittest

import rosbag
import rosgraph
import rospy
import rostest

from formation_stabilization.roslaunch_process import free_port, session_pids

STOP_LIMIT = 15.0   # seconds from SIGINT until the last process of the launch is gone


def started(master_uri):
    """The formation node of the launch on ``master_uri`` has every agent's pose."""
    try:
        return rosgraph.Master('/recording_check', master_uri=master_uri).hasParam('/formation_stabilization/started_at')
    except Exception:
        return False


class Recording(unittest.TestCase):
    def test_sigint_leaves_a_complete_bag(self):
        tmp = tempfile.mkdtemp(prefix='recording-')
        bag = os.path.join(tmp, 'square.bag')
        env = dict(os.environ, ROS_MASTER_URI='http://127.0.0.1:%d' % free_port(), ROS_LOG_DIR=tmp)
        launch = subprocess.Popen(['roslaunch', 'formation_stabilization', 'square.launch', 'record:=true',
                                   'bag:=' + bag, 'real_time_factor:=10', 'seed:=2'],
                                  env=env, start_new_session=True, stdout=subprocess.DEVNULL,
                                  stderr=subprocess.DEVNULL)
        try:
            deadline = time.monotonic() + 60
            master = env['ROS_MASTER_URI']
            while not (os.path.exists(bag + '.active') and started(master)):   # every node up, goals flowing
                self.assertLess(time.monotonic(), deadline, 'the recording did not start')
                self.assertIsNone(launch.poll(), 'roslaunch ended early')
                time.sleep(0.2)
            time.sleep(2.0)
            t0 = time.monotonic()
            os.killpg(launch.pid, signal.SIGINT)       # what Ctrl-C in the terminal does
            launch.wait(timeout=STOP_LIMIT)
            while session_pids(launch.pid):
                self.assertLess(time.monotonic() - t0, STOP_LIMIT, 'processes left: %s' % session_pids(launch.pid))
                time.sleep(0.1)
            rospy.loginfo('every process stopped %.1f s after SIGINT' % (time.monotonic() - t0))
        finally:   # roslaunch puts each node in a process group of its own: kill the session
            for pid in session_pids(launch.pid):
                try:
                    os.kill(pid, signal.SIGKILL)
                except ProcessLookupError:
                    pass
        self.assertFalse(os.path.exists(bag + '.active'), 'the bag was left unfinished (.active)')
        with rosbag.Bag(bag) as b:                   # raises on an unindexed bag
            topics = b.get_type_and_topic_info().topics
        for kind in ('pose', 'robot_pose', 'goal', 'cmd_vel'):
            self.assertGreater(topics.get('/turtle0/' + kind, (None, 0))[1], 0, 'no /turtle0/%s in the bag' % kind)
        self.assertIn('/formation_stabilization/shape_error', topics)
        self.assertNotIn('/clock', topics)
        self.assertNotIn('/rosout', topics)
        self.assertEqual(subprocess.run(['rosbag', 'check', bag], capture_output=True).returncode, 0)


if __name__ == '__main__':
    rospy.init_node('recording_check')
    rostest.rosrun('rosbag_tests', 'recording', Recording)
