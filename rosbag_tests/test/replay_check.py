#!/usr/bin/env python3
"""rostest: a golden comparison of a live formation node with a recorded series bag.

For every goal update the bag recorded, the input poses the recording's node used are found
in the bag (equation (1) run backwards, rosbag_tests.inverse, then the recorded robot_pose
message (or simulator pose) each implied position is, to 1e-6). Those exact poses are fed to the node under test,
configured as the recording was, while this test owns /clock: it advances time by one update
period, so the node ticks once, and the goals it publishes must equal the recorded goals to
1e-9. Where the bag switched formation or rotation, the same service call is made on the node
first, and every such call of the bag must have been made. A node with another h, rotation
convention or b gives other goals and fails.
"""
import threading
import time
import unittest

import numpy as np
import rospy
import rostest
from geometry_msgs.msg import PoseStamped
from rosgraph_msgs.msg import Clock

from formation_stabilization import algorithm
from formation_msgs.srv import SetFormation, SetRotation
from rosbag_tests.bags import SeriesBag
from rosbag_tests.inverse import affine_form, implied_positions

FS = 'formation_stabilization'   # the node under test, relative to this test's namespace
MATCH_TOL = 1e-6                 # an implied input position is this recorded robot_pose
GOAL_TOL = 1e-9                  # the live goal equals the recorded goal
TRIES = 4                        # a tick that raced the poses' delivery is tried again


def bag_states(bag):
    """The formation node's states through the recording: [(formation, theta, action)], the
    first the recording's start, each next one made by the service call ``action`` of the
    scenario's events ({'service': ..., 'request': ...})."""
    p = bag.params
    name, theta = p['formation'], float(p.get('theta', 0.0))
    states = [(name, theta, None)]
    for ev in bag.events:
        act = ev.get('action')
        if ev.get('kind') != 'start' or not act:
            continue
        if act['service'].endswith(FS + '/set_formation'):
            name = act['request']['name']
        elif act['service'].endswith(FS + '/set_rotation'):
            theta = float(act['request']['theta'])
        else:
            continue   # a service of another node (a controller's set_enabled)
        states.append((name, theta, act))
    return states


def recorded_inputs(bag, states):
    """[(state index, input positions n x 2, recorded goals n x 2)] for every recorded update.

    The state of an update is the first state, from the previous update's on (states only
    move forward), whose equation (1) maps a real recorded robot_pose of every agent to the
    recorded goals; the inputs are those recorded poses themselves."""
    p = bag.params
    a = np.array(p['adjacency'], float)
    h = float(p.get('h', 0.25))
    forms = [affine_form(a, np.array(p['formations'][name], float), h, algorithm.rotation_2d(theta))
             for name, theta, _ in states]
    # What the node can have received: the recorded robot_pose messages, and the simulator's
    # poses they are made of (pose_conv copies x, y), for the moments the recorder was not yet
    # subscribed to a robot_pose (at the start of a recording).
    history = [np.array([r[1:3] for r in bag.robot_poses[ag]] + [r[1:3] for r in bag.poses[ag]])
               for ag in bag.agents]
    out, unexplained, cur = [], [], 0
    for t, goals in bag.goal_ticks:
        for k in range(cur, len(states)):
            implied = implied_positions(goals, *forms[k])
            if implied is None:
                continue
            inputs = []
            for i, hist in enumerate(history):
                d = np.hypot(*(hist - implied[i]).T)
                j = int(np.argmin(d))
                if d[j] > MATCH_TOL:
                    break
                inputs.append(hist[j])
            else:
                out.append((k, np.array(inputs), goals))
                cur = k
                break
        else:
            unexplained.append(t)
    return out, unexplained


class Replay(unittest.TestCase):
    def setUp(self):
        self.bag = SeriesBag(rospy.get_param('~bag'))
        self.agents = self.bag.agents
        self.period = 1.0 / float(self.bag.params.get('rate', 10.0))
        self.frame = self.bag.params.get('frame_id', 'world')
        self.cond = threading.Condition()
        self.goals = {}                           # stamp (ns) -> {agent index: (x, y)}
        self.clock = rospy.Publisher('/clock', Clock, queue_size=10, latch=True)
        self.pose_pubs = [rospy.Publisher('%s/robot_pose' % a, PoseStamped, queue_size=10)
                          for a in self.agents]
        self.subs = [rospy.Subscriber('%s/goal' % a, PoseStamped, self._on_goal, i, queue_size=50)
                     for i, a in enumerate(self.agents)]
        rospy.wait_for_service(FS + '/set_formation', timeout=60)
        self.set_formation = rospy.ServiceProxy(FS + '/set_formation', SetFormation)
        self.set_rotation = rospy.ServiceProxy(FS + '/set_rotation', SetRotation)
        self.now = rospy.Time(1.0)
        self.clock.publish(Clock(self.now))
        self._wait_connected()

    def _wait_connected(self):
        """Every publisher and subscriber of this test is connected to the node under test."""
        deadline = time.monotonic() + 60.0
        while time.monotonic() < deadline:
            if all(p.get_num_connections() for p in self.pose_pubs + [self.clock]) and \
                    all(s.get_num_connections() for s in self.subs):
                return
            time.sleep(0.05)
        self.fail('the formation node did not connect to robot_pose, goal and /clock within 60 s')

    def _on_goal(self, msg, i):
        with self.cond:
            self.goals.setdefault(msg.header.stamp.to_nsec(), {})[i] = (msg.pose.position.x,
                                                                        msg.pose.position.y)
            self.cond.notify_all()

    def _tick(self, inputs, settle):
        """Publishes the inputs, waits ``settle`` s, advances /clock one period, returns the
        goals the node published for that instant (None if none within 10 s)."""
        for pub, (x, y) in zip(self.pose_pubs, inputs):
            msg = PoseStamped()
            msg.header.stamp = self.now
            msg.header.frame_id = self.frame
            msg.pose.position.x, msg.pose.position.y = x, y
            msg.pose.orientation.w = 1.0
            pub.publish(msg)
        time.sleep(settle)
        self.now += rospy.Duration.from_sec(self.period)
        key = self.now.to_nsec()
        self.clock.publish(Clock(self.now))
        with self.cond:
            ok = self.cond.wait_for(lambda: len(self.goals.get(key, ())) == len(self.agents), timeout=10.0)
            got = self.goals.pop(key, None)
        if not ok:
            return None
        return np.array([got[i] for i in range(len(self.agents))])

    def _enact(self, action):
        svc = action['service'].rsplit('/', 1)[-1]
        req = action['request']
        if svc == 'set_formation':
            r = self.set_formation(name=req['name'], positions=req.get('positions', []))
        else:
            r = self.set_rotation(theta=float(req['theta']))
        self.assertTrue(r.success, '%s%s refused: %s' % (svc, req, r.message))

    def test_live_goals_equal_the_recorded_goals(self):
        states = bag_states(self.bag)
        ticks, unexplained = recorded_inputs(self.bag, states)
        self.assertGreater(len(ticks), 100, 'too few recorded updates were found in the bag')
        self.assertEqual(unexplained, [], '%d recorded updates have no recorded input poses '
                         '(their times, s)' % len(unexplained))
        name, theta, _ = states[0]   # the recording's start state (the launch loads its params)
        self._enact({'service': 'set_formation', 'request': {'name': name}})
        self._enact({'service': 'set_rotation', 'request': {'theta': theta}})
        cur, enacted, retried = 0, 0, 0
        for k, inputs, recorded in ticks:
            for j in range(cur + 1, k + 1):
                self._enact(states[j][2])
                enacted += 1
            cur = k
            for attempt in range(TRIES):
                live = self._tick(inputs, settle=0.0 if attempt == 0 else 0.1 * 3 ** attempt)
                if live is not None and np.max(np.abs(live - recorded)) <= GOAL_TOL:
                    break
                retried += 1
            self.assertIsNotNone(live, 'the node published no goals for an update at t=%.1f s'
                                 % self.now.to_sec())
            worst = float(np.max(np.abs(live - recorded)))
            self.assertLessEqual(worst, GOAL_TOL, "state '%s' at %.4f rad: the live goals differ from "
                                 'the recorded ones by %.3g m for the same inputs\nlive %s\nrecorded %s'
                                 % (states[k][0], states[k][1], worst, live.tolist(), recorded.tolist()))
        self.assertEqual(enacted, len(states) - 1, 'the bag has %d formation/rotation calls; %d were '
                         're-enacted (a state the bag entered was never seen in its goals)'
                         % (len(states) - 1, enacted))
        rospy.loginfo('replay: %d recorded updates equal live (%d re-ticked after a delivery race), '
                      '%d service calls re-enacted' % (len(ticks), retried, enacted))


if __name__ == '__main__':
    rospy.init_node('replay_check')
    rostest.rosrun('rosbag_tests', 'replay', Replay)
