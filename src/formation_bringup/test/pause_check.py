#!/usr/bin/env python3
"""rostest of ~set_paused (pause.test): while the square forms, /formation_stabilization/set_paused
true holds every turtle where it was when the pause came, as its goals show: from the first goal
that is its hold on (within LAG s simulated of the answer), every goal of that turtle is the
hold, and the hold is within NEAR m of a position the turtle had between the request and that
first goal (its robot_pose when the node, or in distributed mode its formation_agent, took the
pause). From SETTLE s after its first hold goal each turtle is at rest within NEAR m of its hold
(it coasts up to a control period past it and comes back) and stays so for HOLD s, the
formation not reached;
/formation_stabilization/paused is true; a second pause is answered 'already paused' and moves
no hold. Resumed (false), the square is reached."""
import math
import os
import sys
import time
import unittest

import rospy
import rostest
from geometry_msgs.msg import PoseStamped
from std_msgs.msg import Bool
from std_srvs.srv import SetBool

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from e2e_check import wait_formation  # noqa: E402
from estop_check import Watch, sleep_sim  # noqa: E402
from formation_common.status import StatusWatcher  # noqa: E402

FS = '/formation_stabilization'
SETTLE = 3.0      # s simulated from the pause to every turtle at rest at its hold
HOLD = 3.0        # s simulated it must then stay there
NEAR = 0.05       # m from its position when the pause came (goal_tolerance 0.01 m, the pose's lag)
# m a held turtle may move in HOLD s: a turtle that a neighbour holds off its hold point creeps
# (the filter's escape backs it off, its controller brings it back): 0.015 m in CI's make test
STILL = 0.05
# s simulated after the answer within which the pause takes hold: the node's next update (10 Hz),
# in distributed mode the latched ~paused reaching each agent and its next update (10 Hz, jitter),
# and a loaded machine's margin
LAG = 2.0


def latest_pose(watch, agent):
    with watch.lock:
        return watch.poses[agent][-1]


def poses_between(watch, agent, t0, t1):
    with watch.lock:
        return [p for p in watch.poses[agent] if t0 <= p[0] <= t1]


class Pause(unittest.TestCase):
    def test_a_pause_holds_every_turtle_where_it_was_until_resumed(self):
        deadline = time.monotonic() + rospy.get_param('~wall_limit', 240.0)
        watcher = StatusWatcher(FS + '/status')
        st = watcher.wait(lambda s: not s.started.is_zero(), wall_timeout=120.0)
        self.assertIsNotNone(st, 'the formation never started')
        agents = list(st.agents)
        watch = Watch(agents)
        rospy.wait_for_service(FS + '/set_paused', timeout=30.0)
        set_paused = rospy.ServiceProxy(FS + '/set_paused', SetBool)
        paused = []
        goals = {a: [] for a in agents}
        subs = [rospy.Subscriber(FS + '/paused', Bool, lambda m: paused.append(m.data))]
        subs += [rospy.Subscriber('/%s/goal' % a, PoseStamped, lambda m, a=a: goals[a].append(
            (m.header.stamp.to_sec(), m.pose.position.x, m.pose.position.y))) for a in agents]
        sleep_sim(1.0, deadline)          # under way: 1 s simulated after the first update
        moving = {a: True for a in agents}
        t_ask = rospy.get_time()
        res = set_paused(True)
        self.assertTrue(res.success, res.message)
        t_pause = rospy.get_time()
        self.assertFalse(watcher.latest().reached, 'the square was reached before the pause: nothing to hold')
        # each turtle's stillness counts from SETTLE s after its own first hold goal (under load
        # the formation node, which the paced simulator does not wait for, may be late in
        # simulated time)
        sleep_sim(LAG + SETTLE + HOLD, deadline)
        t1 = rospy.get_time()
        self.assertGreaterEqual(t1 - t_pause, LAG + SETTLE + HOLD - 0.1, 'the wall-clock limit ran out while paused')
        lags = []
        for a in agents:
            after = [g for g in list(goals[a]) if t_ask < g[0] <= t1]
            self.assertTrue(after, 'no goal of %s while paused' % a)
            hold = after[-1][1:]
            first = next(k for k, g in enumerate(after) if g[1:] == hold)
            t_hold = after[first][0]
            lags.append(t_hold - t_pause)
            self.assertLess(t_hold - t_pause, LAG, '%s: its goal became its hold %.2f s simulated after the pause '
                            'was answered' % (a, t_hold - t_pause))
            moved = [g for g in after[first:] if g[1:] != hold]
            self.assertFalse(moved, '%s: its goal moved while paused: held at (%.3f, %.3f), then %s'
                             % (a, hold[0], hold[1], moved[:3]))
            then = poses_between(watch, a, t_ask - 0.05, t_hold + 0.05)
            self.assertTrue(then, 'no pose of %s around the pause' % a)
            near = min(math.hypot(hold[0] - px, hold[1] - py) for _, px, py in then)
            self.assertLess(near, NEAR, '%s held at (%.2f, %.2f), %.3f m from every position it had from the '
                            'pause asked (%.2f s) to its first hold goal (%.2f s)' % (a, hold[0], hold[1], near, t_ask, t_hold))
            t0 = t_hold + SETTLE
            travel = watch.travel(t0, t0 + HOLD)
            _, x, y = latest_pose(watch, a)
            off = math.hypot(x - hold[0], y - hold[1])
            self.assertLess(off, NEAR, '%s rests at (%.2f, %.2f), %.3f m from its hold (%.2f, %.2f)'
                            % (a, x, y, off, hold[0], hold[1]))
            self.assertLess(travel.get(a, 0.0), STILL, '%s moved %.3f m while paused, from %.1f s after its hold on'
                            % (a, travel.get(a, 0.0), SETTLE))
            moving[a] = False
        self.assertFalse(any(moving.values()))
        self.assertFalse(watcher.latest().reached, 'the formation was reached while paused: equation (1) went on')
        self.assertTrue(paused and paused[-1], '%s/paused is not true while paused: %s' % (FS, paused[-3:]))
        again = set_paused(True)
        self.assertTrue(again.success and 'already' in again.message, again.message)
        res = set_paused(False)
        self.assertTrue(res.success, res.message)
        took, _ = wait_formation(self, 'square', max(10.0, deadline - time.monotonic()), bound=60.0)
        rospy.loginfo('pause_check: held %d turtles %.1f s, the holds taken %.2f-%.2f s simulated after the '
                      'answer; after the resume the square in %.1f s' % (len(agents), t1 - t_pause, min(lags),
                                                                          max(lags), took))
        self.assertFalse(paused[-1], '%s/paused still true after the resume' % FS)
        for sub in subs:
            sub.unregister()


if __name__ == '__main__':
    rospy.init_node('pause_check')
    rostest.rosrun('formation_bringup', 'pause', Pause)
