#!/usr/bin/env python3
"""rostest: every agent's robot-side topics, services and parameters have the same names with
one_process:=true (one robot_nodes process, or two with robot_processes:=2, each agent's in
the one that hosts it) as with separate pose_conv and first_turn_then_move
nodes, agent.launch's remaps (lossy:=true, safety:=true) included (but for the robot_pose that
robot_nodes hands to the controller in-process: see expected()); each agent's parameters are read where the separate nodes read theirs (turtle2's lower
speed cap holds for turtle2 only), and set_enabled pauses one agent only."""
import os
import subprocess
import threading
import time
import unittest

import rosgraph
import rospy
import rostest
from geometry_msgs.msg import Twist
from std_srvs.srv import SetBool

from headless_turtlesim.kinematics import WORLD
from formation_common.processes import run

AGENTS = ['turtle0', 'turtle1', 'turtle2', 'turtle3']
# the process that hosts each agent's robot side with one_process:=true and robot_processes:=N:
# the agents in order, split as equally as can be, the first process keeping robot_nodes' name
HOSTS = {1: dict.fromkeys(AGENTS, '/robot_nodes'),
         2: {'turtle0': '/robot_nodes', 'turtle1': '/robot_nodes', 'turtle2': '/robot_nodes_2', 'turtle3': '/robot_nodes_2'}}


def expected(lossy, safety, handed_over=False, one_process=False, from_team=False):
    """What the separate nodes of an agent publish (pub), subscribe (sub) and offer (srv), relative
    to the agent's namespace, with agent.launch's remaps for lossy:=true and safety:=true (the
    robot's own safety filter: the controller publishes cmd_vel_wanted, the filter cmd_vel).
    ``handed_over``: robot_nodes passes pose_conv's robot pose to the controller and the filter
    in-process (~intra_process, when nothing sits between them), so nothing subscribes
    robot_pose there; the controller's command reaches the filter in-process in one process
    always, so nothing subscribes cmd_vel_wanted there. ``from_team``: robot_nodes feeds its
    pose_convs from /team_poses (~pose_source team_poses), so nothing subscribes pose."""
    out = {('sub', 'pose'), ('pub', 'robot_pose_sent' if lossy else 'robot_pose'), ('sub', 'robot_pose'),
           ('sub', 'goal'), ('pub', 'cmd_vel_wanted' if safety else 'cmd_vel'),
           ('srv', 'first_turn_then_move/set_enabled')}
    if safety:
        out |= {('pub', 'cmd_vel'), ('pub', 'safety_filter/closest'), ('pub', 'safety_filter/blocked')}
        if not one_process:
            out.add(('sub', 'cmd_vel_wanted'))
    if handed_over:
        out.discard(('sub', 'robot_pose'))
    if from_team:
        out.discard(('sub', 'pose'))
    return out


SEPARATE = ('pose_conv', 'first_turn_then_move', 'safety_filter')   # the robot side's separate nodes


def robot_side(node, agent, one_process, processes=1):
    if one_process:
        return node == HOSTS[processes][agent]
    return node in ['/%s/%s' % (agent, n) for n in SEPARATE]


class RobotNames(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.one_process = rospy.get_param('~one_process')
        cls.processes = rospy.get_param('~robot_processes', 1)
        lossy = rospy.get_param('~lossy')
        cls.safety = rospy.get_param('~safety')   # true: each robot's own filter (safety:=robot)
        # pose_source:=auto is team_poses with one process and the headless simulator
        cls.from_team = cls.one_process and rospy.get_param('~pose_source', 'auto') in ('auto', 'team_poses')
        cls.expected = expected(lossy, cls.safety, cls.one_process and not lossy, cls.one_process, cls.from_team)
        cls.cmd_vel = 'cmd_vel_wanted' if rospy.get_param('~safety') else 'cmd_vel'   # the controllers' output
        cls.deadline = time.monotonic() + rospy.get_param('~wall_limit', 240.0)
        cls.master = rosgraph.Master(rospy.get_name())
        cls.lock = threading.Lock()
        cls.cmds = {a: [] for a in AGENTS}
        for a in AGENTS:
            rospy.Subscriber('/%s/%s' % (a, cls.cmd_vel), Twist, cls._on_cmd, a)

    @classmethod
    def _on_cmd(cls, msg, agent):
        with cls.lock:
            cls.cmds[agent].append((time.monotonic(), msg.linear.x))

    def state(self):
        """{agent: set of (role, name relative to /agent/)} held by robot-side nodes, and every
        node name holding any of them."""
        while True:
            self.assertLess(time.monotonic(), self.deadline, 'robot-side nodes never came up')
            pubs, subs, srvs = self.master.getSystemState()
            got, holders = {a: set() for a in AGENTS}, set()
            for role, entries in (('pub', pubs), ('sub', subs), ('srv', srvs)):
                for name, nodes in entries:
                    for a in AGENTS:
                        prefix = '/%s/' % a
                        # every rospy node offers ~get_loggers and ~set_logger_level: those of
                        # separate nodes are not the robot nodes' interface (robot_nodes has its own)
                        if name.startswith(prefix) and not name.endswith(('/get_loggers', '/set_logger_level')):
                            mine = [n for n in nodes if robot_side(n, a, self.one_process, self.processes)]
                            holders.update(mine)
                            if mine:
                                got[a].add((role, name[len(prefix):]))
            if all(self.expected <= got[a] for a in AGENTS):
                return got, holders
            time.sleep(0.5)

    def test_1_same_names_as_separate_nodes(self):
        got, holders = self.state()
        for a in AGENTS:
            self.assertEqual(got[a], self.expected, a)
        expected_holders = (set(HOSTS[self.processes].values()) if self.one_process else
                            {'/%s/%s' % (a, n) for a in AGENTS for n in SEPARATE[:3 if self.safety else 2]})
        self.assertEqual(holders, expected_holders)
        # and, one process or not, nothing else of the robot side is registered
        all_nodes = set()
        for entries in self.master.getSystemState():
            for _, nodes in entries:
                all_nodes.update(nodes)
        separate = {n for n in all_nodes if n.endswith(tuple('/' + s for s in SEPARATE))}
        self.assertEqual(separate, set() if self.one_process else expected_holders)
        self.assertEqual('/robot_nodes' in all_nodes, self.one_process)
        self.assertEqual('/robot_nodes_2' in all_nodes, self.one_process and self.processes == 2)
        # robot_nodes fed from /team_poses subscribes it, whether or not its filters do
        team_subs = {n for name, nodes in self.master.getSystemState()[1] if name == '/team_poses' for n in nodes}
        if self.from_team:
            self.assertLessEqual(set(HOSTS[self.processes].values()), team_subs, 'robot_nodes reads /team_poses')
        elif self.one_process and not self.safety:
            self.assertFalse(team_subs & set(HOSTS[self.processes].values()), 'pose_source:=pose: no /team_poses')
        tf_pubs = [nodes for name, nodes in self.master.getSystemState()[0] if name == '/tf']
        tf_expected = set(HOSTS[self.processes].values()) if self.one_process else {'/%s/pose_conv' % a for a in AGENTS}
        self.assertTrue(tf_pubs and tf_expected <= set(tf_pubs[0]), 'every pose_conv publishes /tf')
        # without respawn:=true, spawn_agents does not watch for a simulator restart, so it takes
        # no robot_pose (every agent's at full rate, otherwise)
        watched = sorted(name for name, nodes in self.master.getSystemState()[1]
                         if name.endswith('/robot_pose') and '/spawn_agents' in nodes)
        self.assertEqual(watched, [], 'spawn_agents subscribes to robot_pose without respawn')
        for a in AGENTS:   # the parameters agent.launch sets, where both kinds read them
            self.assertAlmostEqual(rospy.get_param('/%s/first_turn_then_move/workspace' % a)[2], WORLD, places=5)

    def wait_for(self, pred, what, timeout=60.0):
        end = min(self.deadline, time.monotonic() + timeout)
        while not pred():
            if time.monotonic() >= end:
                self.fail(what)
            time.sleep(0.1)

    def test_2_each_agent_reads_its_own_parameters(self):
        def fastest(a):
            with self.lock:
                return max((v for _, v in self.cmds[a]), default=0.0)
        self.wait_for(lambda: fastest('turtle2') > 0.1 and max(fastest(a) for a in AGENTS if a != 'turtle2') > 0.25,
                      'the turtles never drove (fastest: %s)' % {a: fastest(a) for a in AGENTS}, timeout=200.0)
        self.assertLessEqual(fastest('turtle2'), 0.2 + 1e-9, "turtle2's max_linear was not read")

    def test_3_set_enabled_pauses_one_agent(self):
        self.state()
        name = '/turtle1/first_turn_then_move/set_enabled'
        rospy.wait_for_service(name, timeout=60.0)
        set_enabled = rospy.ServiceProxy(name, SetBool)
        try:
            self.assertTrue(set_enabled(False).success)
            time.sleep(1.0)
            t0 = time.monotonic()
            time.sleep(2.0)
            with self.lock:
                recent = {a: [c for c in self.cmds[a] if c[0] >= t0] for a in AGENTS}
            self.assertEqual(recent['turtle1'], [], 'a paused controller still publishes')
            for a in ('turtle0', 'turtle2', 'turtle3'):
                self.assertTrue(recent[a], '%s stopped publishing when turtle1 was paused' % a)
        finally:
            self.assertTrue(set_enabled(True).success)
        t1 = time.monotonic()
        self.wait_for(lambda: any(c[0] > t1 for c in self.cmds['turtle1']), 'turtle1 did not resume', 30.0)

    def test_4_bad_configuration_is_fatal_naming_the_parameter(self):
        rospy.set_param('/turtle9/first_turn_then_move/rate', -1.0)
        rospy.set_param('/turtle9/pose_conv/publish_tf', 'yes')
        env = dict(os.environ, PATH='/usr/bin:/bin:' + os.environ.get('PATH', ''))
        for args, names in (
                (['_agents:=[turtle9]'], ['/turtle9/first_turn_then_move/rate', '/turtle9/pose_conv/publish_tf']),
                (['_agents:=[turtle8]', '_pose_conv_remap:={cmd_vel: x}'], ['~pose_conv_remap']),
                (['_agents:=[turtle8, turtle8]'], ['~agents']),
                (['_agents:=[turtle8]', '_tick:=sometimes'], ['~tick']),
                (['_agents:=[turtle8]', '_intra_process:=maybe'], ['~intra_process'])):
            try:
                r = run(['rosrun', 'formation_bringup', 'robot_nodes', '__name:=robot_nodes_bad'] + args,
                        timeout=60.0, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, env=env,
                        universal_newlines=True)
            except subprocess.TimeoutExpired:
                self.fail('robot_nodes with %s did not exit' % args)
            out = r.stdout
            self.assertEqual(r.returncode, 1, out)
            for name in names:
                self.assertIn(name, out)


if __name__ == '__main__':
    rospy.init_node('robot_names_check')
    rostest.rosrun('formation_bringup', 'robot_names', RobotNames)
