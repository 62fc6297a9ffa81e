#!/usr/bin/env python3
"""rostest: formation_markers draws the formation node's state.

The test plays the robots (it publishes every agent's robot_pose, with a yaw of its own) next to
a live formation_stabilization node, and reads /formation_markers/markers as rviz would: a scene
of (ns, id) -> marker kept up to date by ADD, DELETE and DELETEALL. It checks the walls, every
slot against the formation node's status (the formation rotated and centred on the agents'
centroid, worked out here by hand), every goal against the formation node's own goal messages,
the sensing graph's lines or arrows against the config's adjacency, the robots, names and safety
circles; after set_formation and set_rotation the slots follow; an agent whose poses stop has
its markers deleted, and gets them back when its poses come back.

Private parameters: ~config (the formation config the launch loaded, YAML path),
~safety_distance (what the markers node was given), ~stale_timeout (its timeout).
"""
import math
import threading
import time
import unittest

import rospy
import rostest
import yaml
from geometry_msgs.msg import PoseStamped
from visualization_msgs.msg import Marker, MarkerArray

from formation_msgs.msg import FormationStatus
from formation_msgs.srv import SetFormation, SetRotation
from headless_turtlesim.kinematics import WORLD

PER_AGENT = ('slots', 'goals', 'safety', 'robots', 'names')
TOL = 1e-6


def yaw_of(q):
    return math.atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z))


def expected_slots(positions, z, theta):
    """centroid(p) + R(theta) (z_i - centroid(z)), written out."""
    n = len(positions)
    px = sum(p[0] for p in positions) / n
    py = sum(p[1] for p in positions) / n
    zx = sum(q[0] for q in z) / n
    zy = sum(q[1] for q in z) / n
    c, s = math.cos(theta), math.sin(theta)
    return [(px + c * (q[0] - zx) - s * (q[1] - zy), py + s * (q[0] - zx) + c * (q[1] - zy)) for q in z]


class MarkersTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        with open(rospy.get_param('~config')) as f:
            cls.cfg = yaml.safe_load(f)
        cls.agents = cls.cfg['agents']
        n = len(cls.agents)
        cls.safety_distance = float(rospy.get_param('~safety_distance'))
        cls.stale_timeout = float(rospy.get_param('~stale_timeout'))
        # spread over the world, away from the formation, each with its own heading
        cls.poses = [(2.0 + 7.0 * ((i * 0.37) % 1.0), 1.5 + 8.0 * i / max(1, n - 1), -3.0 + 0.7 * i)
                     for i in range(n)]
        cls.silent = set()
        cls.cond = threading.Condition()
        cls.scene = {}
        cls.arrays = 0
        cls.deleted = []
        cls.goals = {}
        cls.status = None
        cls.sub = rospy.Subscriber('/formation_markers/markers', MarkerArray, cls._on_markers, queue_size=20)
        cls.status_sub = rospy.Subscriber('/formation_stabilization/status', FormationStatus, cls._on_status)
        cls.goal_subs = [rospy.Subscriber('/%s/goal' % a, PoseStamped, cls._on_goal, i)
                         for i, a in enumerate(cls.agents)]
        cls.pubs = [rospy.Publisher('/%s/robot_pose' % a, PoseStamped, queue_size=1) for a in cls.agents]
        cls.timer = rospy.Timer(rospy.Duration(0.05), cls._publish)
        rospy.wait_for_service('/formation_stabilization/set_formation', timeout=30)
        cls.set_formation = rospy.ServiceProxy('/formation_stabilization/set_formation', SetFormation)
        cls.set_rotation = rospy.ServiceProxy('/formation_stabilization/set_rotation', SetRotation)

    @classmethod
    def _on_markers(cls, msg):
        with cls.cond:
            for m in msg.markers:
                if m.action == Marker.DELETEALL:
                    cls.scene.clear()
                elif m.action == Marker.DELETE:
                    cls.scene.pop((m.ns, m.id), None)
                    cls.deleted.append((m.ns, m.id))
                else:
                    cls.scene[(m.ns, m.id)] = m
            cls.arrays += 1
            cls.cond.notify_all()

    @classmethod
    def _on_status(cls, msg):
        with cls.cond:
            cls.status = msg
            cls.cond.notify_all()

    @classmethod
    def _on_goal(cls, msg, i):
        with cls.cond:
            cls.goals[i] = (msg.pose.position.x, msg.pose.position.y)

    @classmethod
    def _publish(cls, _event):
        for i, pub in enumerate(cls.pubs):
            if i in cls.silent:
                continue
            x, y, yaw = cls.poses[i]
            m = PoseStamped()
            m.header.stamp = rospy.Time.now()
            m.header.frame_id = 'world'
            m.pose.position.x, m.pose.position.y = x, y
            m.pose.orientation.z, m.pose.orientation.w = math.sin(yaw / 2), math.cos(yaw / 2)
            pub.publish(m)

    def wait_for(self, pred, timeout=20.0, what='the markers'):
        """Waits (wall clock) until ``pred()`` holds under the lock after a new marker array."""
        deadline = time.monotonic() + timeout
        with self.cond:
            while True:
                ok = pred()
                if ok:
                    return ok
                left = deadline - time.monotonic()
                if left <= 0:
                    self.fail('timed out after %.0f s waiting for %s; scene: %s'
                              % (timeout, what, sorted(self.scene)))
                self.cond.wait(left)

    def ns(self, name):
        return {i: m for (n, i), m in self.scene.items() if n == name}

    def formation_state(self):
        """(z rows in agent order, theta) from the formation node's latest status."""
        st = self.status
        rows = [tuple(st.positions[2 * k:2 * k + 2]) for k in range(len(st.agents))]
        by_name = dict(zip(st.agents, rows))
        return [by_name[a] for a in self.agents], st.theta

    def slots_match(self):
        if self.status is None:
            return False
        z, theta = self.formation_state()
        want = expected_slots([p[:2] for p in self.poses], z, theta)
        slots = self.ns('slots')
        return len(slots) == len(self.agents) and all(
            math.hypot(slots[i].pose.position.x - want[i][0], slots[i].pose.position.y - want[i][1]) < TOL
            for i in range(len(self.agents)))

    def everyone_drawn(self):
        return all(len(self.ns(n)) == len(self.agents) for n in PER_AGENT if n != 'safety' or
                   self.safety_distance > 0) and len(self.goals) == len(self.agents)

    def test_1_the_scene_is_the_formation_nodes_state(self):
        self.wait_for(self.everyone_drawn, what='every agent drawn')
        self.wait_for(self.slots_match, what='the slots of the status formation')
        with self.cond:
            walls = self.ns('walls')[0]
            self.assertEqual(walls.type, Marker.LINE_STRIP)
            self.assertEqual(walls.header.frame_id, 'world')
            corners = {(round(p.x, 6), round(p.y, 6)) for p in walls.points}
            w = round(WORLD, 6)
            self.assertEqual(corners, {(0.0, 0.0), (w, 0.0), (w, w), (0.0, w)})
            for i, (x, y, yaw) in enumerate(self.poses):
                robot = self.ns('robots')[i]
                self.assertEqual(robot.type, Marker.ARROW)
                self.assertAlmostEqual(robot.pose.position.x, x, places=6)
                self.assertAlmostEqual(robot.pose.position.y, y, places=6)
                self.assertAlmostEqual(math.remainder(yaw_of(robot.pose.orientation) - yaw, 2 * math.pi), 0.0,
                                       places=6)
                self.assertEqual(self.ns('names')[i].text, self.agents[i])
                self.assertEqual(self.ns('slots')[i].type, Marker.CYLINDER)
                if self.safety_distance > 0:
                    circle = self.ns('safety')[i]
                    self.assertAlmostEqual(circle.scale.x / 2, self.safety_distance / 2)   # the radius
                    self.assertAlmostEqual(circle.pose.position.x, x, places=6)
                    self.assertAlmostEqual(circle.pose.position.y, y, places=6)
            self.assertEqual(self.ns('safety') == {}, self.safety_distance == 0)
            outline = self.ns('formation')[0]
            self.assertEqual(len(outline.points), len(self.agents) + 1)

    def test_2_goals_are_the_formation_nodes_goals(self):
        # the poses stand still, so equation (1) gives the same goals every tick
        def same():
            g = self.ns('goals')
            return len(g) == len(self.agents) and len(self.goals) == len(self.agents) and all(
                math.hypot(g[i].pose.position.x - self.goals[i][0], g[i].pose.position.y - self.goals[i][1]) < TOL
                for i in range(len(self.agents)))
        self.wait_for(same, what="the formation node's goals")

    def test_3_the_graph_is_the_configs_adjacency(self):
        self.wait_for(self.everyone_drawn, what='every agent drawn')
        a = self.cfg['adjacency']
        n = len(self.agents)
        want = {}
        for i in range(n):
            for j in range(n):
                if a[i][j] > 0 and not (a[j][i] > 0 and j < i):
                    want[i * n + j] = (i, j, not a[j][i] > 0)
        with self.cond:
            edges = self.ns('edges')
            self.assertEqual(sorted(edges), sorted(want))
            for k, (i, j, one_way) in want.items():
                m = edges[k]
                self.assertEqual(m.type, Marker.ARROW if one_way else Marker.LINE_STRIP, (i, j))
                start, end = m.points
                # from agent i toward agent j: the start is nearer i, the end nearer j
                pi, pj = self.poses[i], self.poses[j]
                self.assertLess(math.hypot(start.x - pi[0], start.y - pi[1]), 0.5, (i, j))
                self.assertLess(math.hypot(end.x - pj[0], end.y - pj[1]), 0.5, (i, j))

    def test_4_slots_follow_set_formation_and_set_rotation(self):
        self.wait_for(self.slots_match, what='the first slots')
        others = sorted(set(self.cfg['formations']) - {self.status.formation}) or [self.status.formation]
        r = self.set_formation(name=others[0], positions=[])
        self.assertTrue(r.success, r.message)
        r = self.set_rotation(theta=math.pi / 2)
        self.assertTrue(r.success, r.message)
        self.wait_for(lambda: self.status.formation == others[0] and abs(self.status.theta - math.pi / 2) < 1e-9,
                      what='the status of the new formation')
        self.wait_for(self.slots_match, what='the slots of the rotated %s' % others[0])

    def test_5_an_agent_that_leaves_loses_its_markers_and_gets_them_back(self):
        self.wait_for(self.everyone_drawn, what='every agent drawn')
        gone = len(self.agents) - 1
        n = len(self.agents)
        with self.cond:
            touching = {k for k in self.ns('edges') if k // n == gone or k % n == gone}
            del self.deleted[:]
        self.assertTrue(touching)
        self.silent.add(gone)
        started = time.monotonic()

        def all_deleted():
            keys = {(ns, gone) for ns in PER_AGENT if ns != 'safety' or self.safety_distance > 0}
            keys |= {('edges', k) for k in touching}
            return keys <= set(self.deleted) and not (keys & set(self.scene))
        self.wait_for(all_deleted, timeout=self.stale_timeout + 20.0, what='%s deleted' % self.agents[gone])
        self.assertGreater(time.monotonic() - started, 0.8 * self.stale_timeout, 'deleted before it went stale')
        with self.cond:
            for ns in PER_AGENT:
                if ns != 'safety' or self.safety_distance > 0:
                    self.assertEqual(len(self.ns(ns)), n - 1, ns)
            self.assertEqual(len(self.ns('formation')[0].points), n)      # n - 1 slots, closed
        self.silent.discard(gone)
        self.wait_for(self.everyone_drawn, what='%s drawn again' % self.agents[gone])
        with self.cond:
            self.assertTrue(touching <= set(self.ns('edges')))

    def test_6_shutdown_of_the_markers_node_clears_the_scene(self):
        # last: kills the markers node, which must delete everything it drew
        self.wait_for(self.everyone_drawn, what='every agent drawn')
        import rosnode
        rosnode.kill_nodes(['/formation_markers'])
        self.wait_for(lambda: not self.scene, what='the scene cleared at shutdown')


if __name__ == '__main__':
    rospy.init_node('markers_check')
    rostest.rosrun('formation_stabilization', 'markers', MarkersTest)
