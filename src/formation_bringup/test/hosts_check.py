#!/usr/bin/env python3
"""rostest of the distributed mode across hosts (hosts.test, run by make test-hosts in the lab's
network namespace; every robot's nodes on its own namespace-host, started by machines.launch
over ssh). In order:
  1. every robot's nodes run on its own host: their node URIs carry that host's address;
  2. each formation_agent subscribes to exactly its own and its neighbours' robot_pose;
  3. the formation is reached (simulated time from the coordinator's start);
with ~faults:
  4. a robot's link is cut for 5 s during a switch to the line: the lab's emergency stop trips
     (the robot's localization is silent there), every neighbour names it silent and stops its
     goal; after the link is back the stop ends by itself (estop_auto_release) and the line is
     reached, nothing restarted or released by hand;
  5. 200 ms delay and 10 % loss on one robot's link, each way (netem's, link_emulator.py): the
     square is reached;
  6. a robot whose ROS_IP is wrong: a second machines.launch fails within a minute, with a
     message naming the robot and the address;
and all along (checked last) no two robots closer than the safety distance.
Figures (times, the message rate on each link) go to ~report (YAML) when it is set."""
import math
import os
import re
import subprocess
import sys
import tempfile
import time
import unittest
from urllib.parse import urlparse

import numpy as np
import rosgraph
import rospy
import rostest
import yaml
from rosgraph_msgs.msg import Log
from geometry_msgs.msg import PoseStamped, Twist
from std_msgs.msg import Bool, String
from turtlesim.msg import Pose

from e2e_check import wait_formation
from safety_check import Closest
from formation_msgs.srv import SetFormation
from formation_common import processes
from formation_common.status import StatusWatcher

FS = '/formation_stabilization'
HERE = os.path.dirname(os.path.abspath(__file__))
OFFLOADS = ('tx', 'off', 'rx', 'off', 'tso', 'off', 'gso', 'off', 'gro', 'off')   # link_emulator.py's frames
BAD_DELAY, BAD_LOSS = 0.2, 0.1      # s each way, probability each way
ROBOT_NODES = ('pose_conv', 'first_turn_then_move', 'safety_filter', 'formation_agent')
CUT = 5.0            # wall s the link is down
VICTIM = 1           # the robot whose link is cut (turtle1), then the one on a bad link (turtle2)
FIGURES = {}


def sh(*cmd):
    processes.run(cmd, timeout=30.0, check=True)


def link_bytes(link):
    """(rx, tx) bytes and packets of the lab's end of a robot's link (this namespace's /sys)."""
    base = '/sys/class/net/%s/statistics/' % link
    return tuple(int(open(base + f).read()) for f in ('rx_bytes', 'tx_bytes', 'rx_packets', 'tx_packets'))


class Goals:
    """The wall times of every agent's goal messages, and its latest goal."""

    def __init__(self, agents):
        self.times = {a: [] for a in agents}
        self.last = {}
        self.subs = [rospy.Subscriber('/%s/goal' % a, PoseStamped, self.on_goal, a) for a in agents]

    def on_goal(self, msg, a):
        self.times[a].append(time.monotonic())
        self.last[a] = (msg.pose.position.x, msg.pose.position.y)


class Robots:
    """What each robot last did, as the lab sees it: its pose (the simulator's), the command its
    base got (cmd_vel: when, and when it last moved), its filter's ~blocked. What a failed
    formation says of the team: every robot held (the emergency stop), one robot silent, or a
    robot that wants to move and is held by its filter (a deadlock)."""

    def __init__(self, agents):
        self.agents = agents
        self.pose, self.cmd, self.moved, self.blocked = {}, {}, {}, {}
        self.subs = []
        for a in agents:
            self.subs += [rospy.Subscriber('/%s/pose' % a, Pose, self.on_pose, a, queue_size=1),
                          rospy.Subscriber('/%s/cmd_vel' % a, Twist, self.on_cmd, a, queue_size=1),
                          rospy.Subscriber('/%s/safety_filter/blocked' % a, Bool, self.on_blocked, a)]

    def on_pose(self, msg, a):
        self.pose[a] = (msg.x, msg.y, time.monotonic())

    def on_cmd(self, msg, a):
        now = time.monotonic()
        self.cmd[a] = (msg.linear.x, msg.angular.z, now)
        if abs(msg.linear.x) > 1e-6 or abs(msg.angular.z) > 1e-6:
            self.moved[a] = now

    def on_blocked(self, msg, a):
        self.blocked[a] = msg.data

    def describe(self, goals):
        """One line a robot: where it is, its goal, its last command and last motion (wall s ago)."""
        now, out = time.monotonic(), []
        for a in self.agents:
            p, g, c = self.pose.get(a), goals.last.get(a), self.cmd.get(a)
            out.append('%s: at %s, goal %s%s, cmd_vel %s, last moved %s, blocked %s' % (
                a, '(%.2f, %.2f)' % p[:2] if p else 'none', '(%.2f, %.2f)' % g if g else 'none',
                ' (%.2f m away)' % math.hypot(g[0] - p[0], g[1] - p[1]) if p and g else '',
                '(%.2f, %.2f) %.1f s ago' % (c[0], c[1], now - c[2]) if c else 'none',
                '%.1f s ago' % (now - self.moved[a]) if a in self.moved else 'never',
                self.blocked.get(a, 'unknown')))
        return '; '.join(out)


class Silent:
    """Which formation_agents named whom silent (their rosout warnings), with the wall time."""
    PATTERN = re.compile(r'no robot_pose for more than .* from: (.*); goal stopped')

    def __init__(self):
        self.seen = []
        self.sub = rospy.Subscriber('/rosout', Log, self.on_log)   # every node's, not rosout's aggregate

    def on_log(self, msg):
        m = self.PATTERN.search(msg.msg)
        if m and msg.name.endswith('/formation_agent'):
            self.seen.append((time.monotonic(), msg.name.split('/')[1], m.group(1)))


class Stops:
    """The wall times the emergency stop turned on and off (/emergency_stop)."""

    def __init__(self):
        self.changes = []
        self.sub = rospy.Subscriber('/emergency_stop', Bool, self.on_stop)

    def on_stop(self, msg):
        self.changes.append((time.monotonic(), msg.data))

    def first(self, value, after):
        return next((t for t, v in self.changes if v == value and t >= after), None)


class Hosts(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        with open(rospy.get_param('~config')) as f:
            cls.cfg = yaml.safe_load(f)
        with open(rospy.get_param('~layout')) as f:
            cls.layout = yaml.safe_load(f)
        cls.agents = cls.cfg['agents']
        cls.adjacency = np.array(cls.cfg['adjacency'], float)
        cls.master = rosgraph.Master('/hosts_check')
        cls.closest = Closest(cls.agents)
        cls.goals = Goals(cls.agents)
        cls.silent = Silent()
        cls.stops = Stops()
        cls.robots = Robots(cls.agents)
        cls.formed = False           # the first formation reached (test 3): the fault tests start from it
        cls.switch = rospy.ServiceProxy(FS + '/set_formation', SetFormation)
        cls.links0 = {a: (time.monotonic(), link_bytes(r['lab_link'])) for a, r in cls.layout['robots'].items()}

    def neighbours(self, i):
        return [self.agents[j] for j in np.nonzero(self.adjacency[i])[0]]

    def sensed_by(self, victim):
        """The agents whose goals need ``victim``'s pose."""
        k = self.agents.index(victim)
        return [a for i, a in enumerate(self.agents) if self.adjacency[i][k] > 0]

    def diagnosis(self, t0):
        """What held the team, for a failure message: the emergency stop, the formation node's
        silent and waiting agents, and each robot's pose, goal, command and filter."""
        st = StatusWatcher(FS + '/status').wait(wall_timeout=5.0)
        try:
            reason = rospy.wait_for_message('/emergency_stop/reason', String, timeout=5.0).data
        except rospy.ROSException:
            reason = 'unknown (no /emergency_stop/reason)'
        return ('emergency stop changes (wall s, on): %s, reason %r; formation node: %s; robots: %s' % (
            [(round(t - t0, 1), v) for t, v in self.stops.changes[-6:]], reason,
            'no status' if st is None else 'shape error %.3f, silent %s, waiting %s' % (
                st.shape_error, list(st.silent), list(st.waiting)),
            self.robots.describe(self.goals)))

    def wait_formation(self, name, wall_limit):
        """e2e_check.wait_formation, and on a failure what held the team."""
        t0 = time.monotonic()
        try:
            return wait_formation(self, name, wall_limit)
        except AssertionError as e:
            raise AssertionError('%s; %s' % (e, self.diagnosis(t0))) from None

    def needs_formation(self):
        if not self.formed:
            self.skipTest('the first formation was not reached (test_3 says what held the team)')

    def test_1_every_robot_node_runs_on_its_own_host(self):
        deadline = time.monotonic() + 180.0
        wrong = {}
        while time.monotonic() < deadline:
            wrong = {}
            for a in self.agents:
                for node in ROBOT_NODES:
                    name = '/%s/%s' % (a, node)
                    try:
                        host = urlparse(self.master.lookupNode(name)).hostname
                    except rosgraph.MasterError:
                        host = None
                    if host != self.layout['robots'][a]['address']:
                        wrong[name] = host
            if not wrong:
                break
            time.sleep(0.5)
        self.assertEqual(wrong, {}, 'nodes not up or not on their robot\'s host (node: its URI\'s host)')
        rospy.loginfo('hosts_check: every robot node on its own host')

    def test_2_each_agent_subscribes_to_its_neighbours_only(self):
        deadline = time.monotonic() + 60.0
        while True:
            _, subs, _ = self.master.getSystemState()
            wrong = {}
            for i, a in enumerate(self.agents):
                node = '/%s/formation_agent' % a
                got = sorted(t for t, nodes in subs if node in nodes and t.endswith('/robot_pose'))
                want = sorted('/%s/robot_pose' % b for b in [a] + self.neighbours(i))
                if got != want:
                    wrong[a] = (got, want)
            if not wrong or time.monotonic() > deadline:
                break
            time.sleep(0.5)
        self.assertEqual(wrong, {}, 'agent: (its robot_pose subscriptions, its own and its neighbours\')')

    def test_3_formation_reached(self):
        st = StatusWatcher(FS + '/status').wait(wall_timeout=120.0)
        self.assertIsNotNone(st, 'no status of the coordinator')
        t0 = time.monotonic()
        took, touched = self.wait_formation(st.formation, 300.0)
        type(self).formed = True
        FIGURES['first_formation'] = {'formation': st.formation, 'sim_s': round(took, 2),
                                      'wall_s': round(time.monotonic() - t0, 1)}
        self.assertEqual(touched, [], 'a turtle touched a wall')

    def test_4_a_cut_link_stops_the_neighbours_and_the_team_recovers(self):
        self.needs_formation()
        if not rospy.get_param('~faults'):
            self.skipTest('~faults false')
        victim = self.agents[VICTIM]
        link = self.layout['robots'][victim]['lab_link']
        others = self.sensed_by(victim)
        self.assertTrue(others, 'nobody senses %s' % victim)
        target = 'line' if 'line' in self.cfg['formations'] else self.cfg['formation']
        r = self.switch(name=target, positions=[])
        self.assertTrue(r.success, r.message)
        time.sleep(0.5)
        cut = time.monotonic()
        sh('ip', 'link', 'set', link, 'down')
        try:
            time.sleep(CUT)
        finally:
            sh('ip', 'link', 'set', link, 'up')
        back = time.monotonic()
        rospy.loginfo('hosts_check: %s link %s was down %.1f s' % (victim, link, back - cut))
        took, _ = self.wait_formation(target, 300.0)
        reached = time.monotonic() - 1.0      # wait_formation returns once it has held 1 s
        # the lab's emergency stop could not see turtle1 either: every robot held, then let go
        stopped, released = self.stops.first(True, cut), self.stops.first(False, back)
        self.assertIsNotNone(stopped, 'the emergency stop did not trip while %s was not seen' % victim)
        self.assertLess(stopped, back, 'the emergency stop tripped only after the link was back')
        self.assertIsNotNone(released, 'the emergency stop was not released after the link came back')
        named = {}
        for t, who, what in self.silent.seen:
            if cut <= t <= back + 1.0 and victim in what and who not in named:
                named[who] = t - cut
        missing = sorted(set(others) - set(named))
        self.assertEqual(missing, [], 'these neighbours of %s did not name it silent during the cut' % victim)
        # stopped: no goal from the time it named the victim silent until the link came back
        still = {a: [round(t - cut, 2) for t in self.goals.times[a] if cut + named[a] + 0.3 < t < back]
                 for a in others}
        self.assertEqual({a: v for a, v in still.items() if v}, {}, 'goals published after naming %s silent '
                         '(s after the cut)' % victim)
        FIGURES['link_cut'] = {'robot': victim, 'down_s': round(back - cut, 2),
                               'cut_to_neighbours_stopped_s': {a: round(v, 2) for a, v in sorted(named.items())},
                               'cut_to_emergency_stop_s': round(stopped - cut, 2),
                               'return_to_emergency_stop_released_s': round(released - back, 2),
                               'return_to_formation_reached_s': round(reached - back, 1), 'formation': target}

    def test_5_a_bad_link_still_reaches_the_formation(self):
        self.needs_formation()
        if not rospy.get_param('~faults'):
            self.skipTest('~faults false')
        victim = self.agents[VICTIM + 1]
        link = self.layout['robots'][victim]['lab_link']
        # netem's delay and loss, both ways, in user space (this kernel has no sch_netem): the
        # robot's link taken off the bridge, link_emulator.py between it and a new port of it
        port, free = 'w' + link, 'x' + link
        sh('ip', 'link', 'add', port, 'type', 'veth', 'peer', 'name', free)
        emulator = None
        try:
            for dev in (port, free):
                sh('ethtool', '-K', dev, *OFFLOADS)
                sh('ip', 'link', 'set', dev, 'up')
            sh('ip', 'link', 'set', port, 'master', 'br0')
            sh('ip', 'link', 'set', link, 'nomaster')
            with processes.started([sys.executable, os.path.join(HERE, 'link_emulator.py'), link, free,
                                    '--delay', str(BAD_DELAY), '--loss', str(BAD_LOSS)], stop_timeout=10.0,
                                   stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True) as emulator:
                target = self.cfg['formation']
                r = self.switch(name=target, positions=[])
                self.assertTrue(r.success, r.message)
                t0 = time.monotonic()
                self.wait_formation(target, 300.0)
                FIGURES['bad_link'] = {'robot': victim, 'delay_s': BAD_DELAY, 'loss': BAD_LOSS, 'formation': target,
                                       'wall_s': round(time.monotonic() - t0 - 1.0, 1),
                                       'emergency_stops': sum(1 for t, v in self.stops.changes if v and t >= t0)}
        finally:
            if emulator is not None:      # stopped by SIGINT: its last line counts the frames
                out = emulator.stdout.read().strip()
                rospy.loginfo('hosts_check: %s' % out.replace('\n', '; '))
                FIGURES.setdefault('bad_link', {})['emulator'] = out.splitlines()[-1] if out else ''
            for cmd in (('ip', 'link', 'set', link, 'master', 'br0'), ('ip', 'link', 'del', port)):
                processes.run(cmd, timeout=30.0)

    def test_6_a_wrong_ros_ip_fails_fast_naming_the_robot(self):
        if not rospy.get_param('~faults'):
            self.skipTest('~faults false')
        victim = self.agents[2]
        wrong = self.layout['lab'].rsplit('.', 1)[0] + '.250'      # no host has it
        with open(rospy.get_param('~hosts')) as f:
            hosts = yaml.safe_load(f)
        hosts['hosts'][victim]['ros_ip'] = wrong
        fd, path = tempfile.mkstemp(suffix='.hosts.yaml')
        with os.fdopen(fd, 'w') as f:
            yaml.safe_dump(hosts, f)
        port = 11400
        env = dict(os.environ, ROS_MASTER_URI='http://%s:%d' % (self.layout['lab'], port))
        t0 = time.monotonic()
        out = b''
        try:
            # SIGINT on the way out (a clean roslaunch stop: its robots' nodes too)
            with processes.started(['roslaunch', '-p', str(port), 'formation_bringup', 'machines.launch', 'sim:=headless',
                                    'config:=' + rospy.get_param('~config'), 'hosts:=' + path],
                                   stdout=subprocess.PIPE, stderr=subprocess.STDOUT, env=env) as p:
                try:
                    out, _ = p.communicate(timeout=90.0)
                except subprocess.TimeoutExpired:
                    pass
        finally:
            os.unlink(path)
        took = time.monotonic() - t0
        out = out.decode(errors='replace')
        # robot_env.sh's own message (roslaunch echoes the command line too: not that one)
        lines = [ln for ln in out.splitlines() if 'robot_env.sh: robot %s ' % victim in ln and wrong in ln]
        rospy.loginfo('hosts_check: the launch with %s ROS_IP=%s ended in %.1f s (exit %s): %s'
                      % (victim, wrong, took, p.returncode, lines[:1]))
        self.assertLess(took, 60.0, 'the launch with a wrong ROS_IP did not fail within 60 s:\n' + out[-3000:])
        self.assertTrue(lines, 'no message naming %s and %s:\n%s' % (victim, wrong, out[-3000:]))
        FIGURES['wrong_ros_ip'] = {'robot': victim, 'ros_ip': wrong, 'failed_after_s': round(took, 1),
                                   'message': lines[0].strip()}

    def test_7_safety_distance_kept_throughout(self):
        distance = rospy.get_param('/%s/safety_filter/safety_distance' % self.agents[0])
        d, pair = self.closest.closest
        FIGURES['closest_approach_m'] = round(d, 3)
        self.assertIsNotNone(pair, 'no two robots\' poses seen')
        self.assertGreaterEqual(d, distance, 'robots %s came %.3f m close (< %.2f m)' % (pair, d, distance))

    @classmethod
    def tearDownClass(cls):
        now = time.monotonic()
        rates = {}
        for a, (t0, b0) in cls.links0.items():
            b1 = link_bytes(cls.layout['robots'][a]['lab_link'])
            dt = now - t0
            # the lab end's rx is what the robot sent, its tx what the robot received
            rates[a] = {'robot_sent_kB_s': round((b1[0] - b0[0]) / dt / 1e3, 1),
                        'robot_received_kB_s': round((b1[1] - b0[1]) / dt / 1e3, 1),
                        'packets_s': round((b1[2] - b0[2] + b1[3] - b0[3]) / dt)}
        FIGURES['links'] = rates
        FIGURES['agents'] = len(cls.agents)
        rospy.loginfo('hosts_check: figures %s' % FIGURES)
        report = rospy.get_param('~report', '')
        if report:
            with open(report, 'w') as f:
                yaml.safe_dump(FIGURES, f, sort_keys=True)


if __name__ == '__main__':
    rospy.init_node('hosts_check')
    rostest.rosrun('formation_bringup', 'hosts', Hosts)
