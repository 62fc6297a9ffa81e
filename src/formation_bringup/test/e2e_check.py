#!/usr/bin/env python3
"""rostest: watching the simulator's own poses, the turtles reach the formation (shape error
under the tolerance, held 1 s) within a bound of simulated time, and never touch a wall."""
import threading
import time
import unittest

import numpy as np
import rospy
import rostest
from turtlesim.msg import Pose

from formation_stabilization import algorithm
from formation_common.status import StatusWatcher, positions, started
from headless_turtlesim.kinematics import WORLD

FS = 'formation_stabilization'


def wait_formation(case, name, wall_limit, bound=None):
    """Watches the simulator's poses until the turtles hold formation ``name`` (shape error under
    the tolerance for 1 s of ROS time, judged here, not by the formation node); fails ``case``
    past ``bound`` simulated seconds from the formation node's first update (its status'
    ``started``: the time nodes take to start is not counted) or past the wall-clock limit.
    Returns (simulated seconds taken, turtles that touched a wall)."""
    deadline = time.monotonic() + wall_limit
    watcher = StatusWatcher(FS + '/status')
    st = watcher.wait(lambda s: s.formation == name, wall_limit)
    case.assertIsNotNone(st, 'no status of the formation node with formation %r' % name)
    agents = list(st.agents)
    z = np.array(positions(st), float)
    r = algorithm.rotation_2d(st.theta)
    tol = rospy.get_param(FS + '/reached_tolerance', 0.1)
    last, touched = {}, []
    state = dict(t0=None, below=None, err=float('inf'), took=None, late=None)
    done = threading.Event()

    def judge(now):
        """At every simulator step (agent 0's pose): the shape error and how long it has held."""
        s = watcher.latest()
        if s is None or not started(s) or len(last) < len(agents):
            return
        if state['t0'] is None or now < state['t0']:   # the first update, or the clock restarted
            state['t0'], state['below'] = min(now, s.started.to_sec()), None
        err = state['err'] = algorithm.shape_error(np.array([last[i] for i in range(len(agents))]), z, r)
        if err < tol:
            state['below'] = now if state['below'] is None else state['below']
            if now - state['below'] >= 1.0:
                state['took'] = state['below'] - state['t0']
                done.set()
        else:
            state['below'] = None
        if bound is not None and now - state['t0'] >= bound:
            state['late'] = now - state['t0']
            done.set()

    def on_pose(msg, i):
        last[i] = (msg.x, msg.y)
        if not (0.0 < msg.x < WORLD and 0.0 < msg.y < WORLD):
            touched.append((agents[i], msg.x, msg.y))
        if i == 0 and not done.is_set():
            judge(rospy.get_time())
    subs = [rospy.Subscriber('/%s/pose' % a, Pose, on_pose, i) for i, a in enumerate(agents)]
    try:
        done.wait(max(0.0, deadline - time.monotonic()))
        case.assertTrue(done.is_set(), 'not reached within the wall-clock limit (shape error %.3f, poses from %d '
                        'turtles)' % (state['err'], len(last)))
        case.assertIsNone(state['late'], 'not reached within %s s simulated (shape error %.3f)'
                          % (bound, state['err']))
        rospy.loginfo('%s reached after %.1f s simulated (shape error %.3f m)' % (name, state['took'], state['err']))
        return state['took'], touched
    finally:
        for s in subs:
            s.unregister()
        watcher.close()


class EndToEnd(unittest.TestCase):
    def test_formation_reached_inside_the_world(self):
        _, touched = wait_formation(self, rospy.get_param('~formation'), rospy.get_param('~wall_limit', 300.0),
                                    rospy.get_param('~bound'))
        self.assertEqual(touched, [], 'a turtle touched a wall')


if __name__ == '__main__':
    rospy.init_node('e2e_check')
    rostest.rosrun('formation_bringup', 'e2e', EndToEnd)
