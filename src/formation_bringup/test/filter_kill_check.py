#!/usr/bin/env python3
"""rostest: a robot whose own safety filter is killed gets no command and stops by its base's
command timeout: it does not drive on its last command for longer than the simulator's 1 s
(simulated time), and nothing else commands it in the meantime."""
import os
import signal
import sys
import threading
import time
import unittest

import rospy
import rostest
from geometry_msgs.msg import Twist
from turtlesim.msg import Pose

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from respawn_check import pid_of  # noqa: E402
from formation_common.status import StatusWatcher  # noqa: E402

COMMAND_TIMEOUT = 1.0      # s of simulated time: turtlesim's (headless_turtlesim.kinematics)
STEP = 0.016               # s, one simulator step: the timeout is seen at the first step past it


class FilterKill(unittest.TestCase):
    def test_a_robot_whose_filter_is_killed_stops_within_the_base_timeout(self):
        wall_limit = rospy.get_param('~wall_limit', 150.0)
        deadline = time.monotonic() + wall_limit
        st = StatusWatcher('formation_stabilization/status').wait(wall_timeout=wall_limit)
        self.assertIsNotNone(st, 'no status of the formation node')
        lock = threading.Lock()
        moving = threading.Event()
        state = {'victim': None, 'killed_at': None, 'stopped_at': None, 'cmds_after': 0, 'last': {}}

        def on_pose(msg, agent):
            now = rospy.get_time()
            with lock:
                state['last'][agent] = (now, msg.linear_velocity, msg.angular_velocity)
                if state['victim'] is None and abs(msg.linear_velocity) > 0.2:
                    state['victim'] = agent
                    moving.set()
                if agent == state['victim'] and state['killed_at'] is not None and state['stopped_at'] is None \
                        and msg.linear_velocity == 0.0 and msg.angular_velocity == 0.0:
                    state['stopped_at'] = now

        def on_cmd(msg, agent):
            with lock:
                if agent == state['victim'] and state['killed_at'] is not None:
                    state['cmds_after'] += 1
        subs = [rospy.Subscriber('/%s/pose' % a, Pose, on_pose, a) for a in st.agents]
        subs += [rospy.Subscriber('/%s/cmd_vel' % a, Twist, on_cmd, a) for a in st.agents]
        self.assertTrue(moving.wait(max(1.0, deadline - time.monotonic())), 'no turtle drove at 0.2 m/s')
        victim = state['victim']
        pid = pid_of('/%s/safety_filter' % victim)
        os.kill(pid, signal.SIGKILL)
        with lock:
            state['killed_at'] = rospy.get_time()
        while time.monotonic() < deadline and state['stopped_at'] is None:
            time.sleep(0.05)
        for s in subs:
            s.unregister()
        self.assertIsNotNone(state['stopped_at'], '%s still moving %.0f s after its filter was killed'
                             % (victim, wall_limit))
        took = state['stopped_at'] - state['killed_at']
        rospy.loginfo('filter_kill_check: killed %s/safety_filter (pid %d) at %.3f s; stopped %.3f s later; '
                      '%d commands after the kill' % (victim, pid, state['killed_at'], took, state['cmds_after']))
        self.assertLessEqual(took, COMMAND_TIMEOUT + 2 * STEP, '%s drove %.3f s on its last command' % (victim, took))
        # a command already on its way when the kill came may land; none may come after that
        self.assertLessEqual(state['cmds_after'], 1, 'someone else commanded %s' % victim)


if __name__ == '__main__':
    rospy.init_node('filter_kill_check')
    rostest.rosrun('formation_bringup', 'filter_kill', FilterKill)
