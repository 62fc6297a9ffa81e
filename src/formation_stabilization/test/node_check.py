#!/usr/bin/env python3
"""rostest: the formation node's goals equal equation (1), its services switch the formation and
rotation, and bad requests are refused while it keeps running."""
import math
import time
import unittest

import rospy
import rostest
from std_msgs.msg import Float64

from fixed_poses import FixedPoses
from formation_msgs.srv import SetFormation, SetRotation
from formation_common.status import StatusWatcher, positions, started

AGENTS = ['turtle0', 'turtle1', 'turtle2', 'turtle3']
POSITIONS = [(1.0, 2.0), (8.5, 1.5), (6.0, 9.0), (2.5, 7.0)]
SQUARE = [(0, 0), (0, 3), (3, 3), (3, 0)]
LINE = [(0, 0), (1, 1), (2, 2), (3, 3)]


def equation_1(p, z, theta, h=0.25):
    """The report's update written out agent by agent, independently of the package's module."""
    n = len(p)
    a = [[0.0 if i == j else 1.0 / 3.0 for j in range(n)] for i in range(n)]
    d = [sum(row) for row in a]
    b = [(d[i] * z[i][0] - sum(a[i][j] * z[j][0] for j in range(n)),
          d[i] * z[i][1] - sum(a[i][j] * z[j][1] for j in range(n))) for i in range(n)]
    c, s = math.cos(theta), math.sin(theta)
    out = []
    for i in range(n):
        sx = sum(a[i][j] * p[j][0] for j in range(n) if j != i) + c * b[i][0] - s * b[i][1]
        sy = sum(a[i][j] * p[j][1] for j in range(n) if j != i) + s * b[i][0] + c * b[i][1]
        out.append(((1 - h) * p[i][0] + h / d[i] * sx, (1 - h) * p[i][1] + h / d[i] * sy))
    return out


class FormationNodeTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.errors = []
        cls.fixture = FixedPoses(AGENTS, POSITIONS)
        cls.goals = cls.fixture.goals
        cls.wait_goals = staticmethod(cls.fixture.wait_goals)
        cls.status = StatusWatcher('/formation_stabilization/status')
        cls.err_sub = rospy.Subscriber('/formation_stabilization/shape_error', Float64,
                                       lambda m: cls.errors.append(m.data))
        rospy.wait_for_service('/formation_stabilization/set_formation', timeout=20)
        cls.set_formation = rospy.ServiceProxy('/formation_stabilization/set_formation', SetFormation)
        cls.set_rotation = rospy.ServiceProxy('/formation_stabilization/set_rotation', SetRotation)

    def test_1_goals_are_equation_1(self):
        self.assertLess(self.wait_goals(equation_1(POSITIONS, SQUARE, 0.0)), 1e-9)
        for i in range(len(AGENTS)):
            self.assertEqual(self.goals[i][2], 'world')
            self.assertEqual(self.goals[i][3], 1.0)
        # published right after the goals of the same update, on a connection of its own: it may
        # come a little after them (seen once beside a full make test)
        deadline = time.monotonic() + 10.0
        while not self.errors and time.monotonic() < deadline:
            time.sleep(0.05)
        self.assertTrue(self.errors, 'no shape_error published')

    def test_2_set_formation_line(self):
        r = self.set_formation(name='line', positions=[])
        self.assertTrue(r.success, r.message)
        self.assertLess(self.wait_goals(equation_1(POSITIONS, LINE, 0.0)), 1e-9)

    def test_3_set_rotation(self):
        self.set_formation(name='line', positions=[])
        r = self.set_rotation(theta=math.pi / 2)
        self.assertTrue(r.success, r.message)
        self.assertLess(self.wait_goals(equation_1(POSITIONS, LINE, math.pi / 2)), 1e-9)

    def test_4_custom_positions(self):
        z = [(0, 0), (2, 0), (2, 1), (0, 1)]
        self.set_rotation(theta=0.3)
        r = self.set_formation(name='', positions=[c for row in z for c in row])
        self.assertTrue(r.success, r.message)
        self.assertLess(self.wait_goals(equation_1(POSITIONS, z, 0.3)), 1e-9)

    def test_5_bad_requests_refused_node_unchanged(self):
        self.set_rotation(theta=0.0)
        self.assertTrue(self.set_formation(name='square', positions=[]).success)
        before = equation_1(POSITIONS, SQUARE, 0.0)
        self.assertLess(self.wait_goals(before), 1e-9)
        bad = [dict(name='hexagon', positions=[]),               # unknown name
               dict(name='', positions=[0.0, 1.0, 2.0]),          # wrong size
               dict(name='', positions=[0.0] * 7 + [float('nan')]),
               dict(name='', positions=[0.0] * 7 + [float('inf')]),
               dict(name='', positions=[])]
        for req in bad:
            r = self.set_formation(**req)
            self.assertFalse(r.success, 'accepted %r' % (req,))
            self.assertTrue(r.message, 'no reason given for %r' % (req,))
        for theta in (float('nan'), float('inf'), -float('inf')):
            r = self.set_rotation(theta=theta)
            self.assertFalse(r.success)
            self.assertIn('theta', r.message)
        self.assertIn('hexagon', self.set_formation(name='hexagon', positions=[]).message)
        self.assertIn('8', self.set_formation(name='', positions=[1.0]).message)
        # still running, still the square, unrotated
        self.fixture.clear()
        self.assertLess(self.wait_goals(before), 1e-9)

    def test_6_status_follows_the_node(self):
        """~status says what the node does: formation, rotation, shape, change count; it is
        republished at once on a change; the node writes no parameters at run time."""
        self.assertTrue(self.set_rotation(theta=0.0).success)
        self.assertTrue(self.set_formation(name='square', positions=[]).success)
        self.assertLess(self.wait_goals(equation_1(POSITIONS, SQUARE, 0.0)), 1e-9)
        st = self.status.wait(lambda s: s.formation == 'square' and started(s), 20.0)
        self.assertIsNotNone(st, 'no status with the square started')
        self.assertEqual(list(st.agents), AGENTS)
        self.assertEqual(positions(st), [list(map(float, p)) for p in SQUARE])
        self.assertEqual(st.header.frame_id, 'world')
        self.assertEqual((list(st.waiting), list(st.silent)), ([], []))
        self.assertFalse(st.reached)           # the fixed poses are no square
        self.assertTrue(math.isnan(st.reached_in))
        self.assertGreater(st.shape_error, 0.5)
        change = st.change
        self.assertTrue(self.set_rotation(theta=0.7).success)
        st = self.status.wait(lambda s: s.change == change + 1, 5.0)
        self.assertIsNotNone(st, 'no status after set_rotation')
        self.assertAlmostEqual(st.theta, 0.7)
        self.assertEqual(st.formation, 'square')
        self.assertTrue(self.set_formation(name='line', positions=[]).success)
        st = self.status.wait(lambda s: s.change == change + 2, 5.0)
        self.assertEqual((st.formation, positions(st)), ('line', [list(map(float, p)) for p in LINE]))
        self.assertTrue(self.set_rotation(theta=0.0).success)
        for key in ('started_at', 'reached_in'):
            self.assertFalse(rospy.has_param('/formation_stabilization/' + key), key)
        self.assertEqual(rospy.get_param('/formation_stabilization/formation'), 'square')  # the config's


if __name__ == '__main__':
    rospy.init_node('formation_node_check')
    rostest.rosrun('formation_stabilization', 'formation_node', FormationNodeTest)
