#!/usr/bin/env python3
"""rostest of sim:=none (sim_none.test): the test is the robots. Each robot publishes its pose
(turtlesim/Pose on <agent>/pose, 50 Hz, as a localization) and moves by the latest cmd_vel it
got (a unicycle; a command older than 1 s stops it, as a base's timeout), on wall time.
  1. with no simulator and no spawner, the robots are driven towards the square;
  2. turtle2's localization goes silent: the emergency stop trips by itself within its
     pose_timeout, every base command is zero from one control period after it on (with a
     loaded machine's margin) and stays zero for 3 s; a release is refused while turtle2 is
     silent; its localization back, the release is accepted and the square is reached.
With ~localization (a topic with {agent}: sim_none.test lab:=true) each robot publishes a
geometry_msgs/PoseStamped there instead, as a motion capture does, and with ~base_cmd_vel it
moves by that topic instead of cmd_vel (a TurtleBot 2's mobile_base/commands/velocity), and
nothing may be published on its cmd_vel."""
import math
import threading
import time
import unittest

import numpy as np
import rospy
import rostest
from geometry_msgs.msg import PoseStamped, Twist
from std_msgs.msg import Bool
from std_srvs.srv import SetBool
from turtlesim.msg import Pose

from formation_common.status import StatusWatcher, positions
from formation_stabilization import algorithm

RATE = 50.0            # Hz of the robots' poses and motion
TIMEOUT = 1.0          # s: a base stops on a command this old
PERIOD = 0.05          # s: the control period (20 Hz)
MARGIN = 0.25          # s of wall time on top of it, for a loaded machine (measured: under 0.03)
HOLD = 3.0
VICTIM = 'turtle2'
STARTS = [(2.0, 2.0, 0.0), (8.5, 2.5, 1.5), (3.0, 8.0, -1.0), (8.0, 8.5, 3.0)]   # m, m, rad


class Robots:
    """The robots' bodies: pose and motion in wall time, one thread."""

    def __init__(self, agents, localization='', base_cmd_vel='cmd_vel'):
        self.lock = threading.Lock()
        self.agents = agents
        self.state = {a: list(STARTS[i]) for i, a in enumerate(agents)}
        self.cmd = {a: (0.0, 0.0, -math.inf) for a in agents}
        self.cmds = {a: [] for a in agents}       # (wall time, v, w) of every command
        self.silent = set()
        self.stamped = bool(localization)
        self.pubs = {a: rospy.Publisher(localization.replace('{agent}', a), PoseStamped, queue_size=1)
                     if self.stamped else rospy.Publisher('/%s/pose' % a, Pose, queue_size=1) for a in agents}
        self.subs = [rospy.Subscriber('/%s/%s' % (a, base_cmd_vel), Twist, self.on_cmd, a) for a in agents]
        self.stray = {a: 0 for a in agents}     # messages on cmd_vel when the base listens elsewhere
        if base_cmd_vel != 'cmd_vel':
            self.subs += [rospy.Subscriber('/%s/cmd_vel' % a, Twist, self.on_stray, a) for a in agents]
        self.thread = threading.Thread(target=self.run, daemon=True)
        self.thread.start()

    def on_cmd(self, msg, a):
        now = time.monotonic()
        with self.lock:
            self.cmd[a] = (msg.linear.x, msg.angular.z, now)
            self.cmds[a].append((now, msg.linear.x, msg.angular.z))

    def on_stray(self, msg, a):
        with self.lock:
            self.stray[a] += 1

    def publish(self, a, x, y, th):
        if not self.stamped:
            self.pubs[a].publish(Pose(x=x, y=y, theta=th))
            return
        m = PoseStamped()
        m.header.stamp, m.header.frame_id = rospy.Time.now(), 'world'
        m.pose.position.x, m.pose.position.y = x, y
        m.pose.orientation.z, m.pose.orientation.w = math.sin(th / 2.0), math.cos(th / 2.0)
        self.pubs[a].publish(m)

    def run(self):
        last = time.monotonic()
        while not rospy.is_shutdown():
            time.sleep(1.0 / RATE)
            now = time.monotonic()
            dt, last = now - last, now
            with self.lock:
                for a in self.agents:
                    v, w, t = self.cmd[a]
                    if now - t > TIMEOUT:
                        v = w = 0.0
                    x, y, th = self.state[a]
                    self.state[a] = [x + v * math.cos(th) * dt, y + v * math.sin(th) * dt, th + w * dt]
                poses = {a: list(s) for a, s in self.state.items() if a not in self.silent}
            for a, (x, y, th) in poses.items():
                self.publish(a, x, y, th)

    def positions(self):
        with self.lock:
            return np.array([self.state[a][:2] for a in self.agents])

    def moving_after(self, t0):
        with self.lock:
            return {a: [(round(t - t0, 3), v, w) for t, v, w in cs if t > t0 and (v or w)][:3]
                    for a, cs in self.cmds.items() if any(t > t0 and (v or w) for t, v, w in cs)}


class SimNone(unittest.TestCase):
    def test_robots_driven_stopped_by_a_silent_localization_then_the_square(self):
        deadline = time.monotonic() + rospy.get_param('~wall_limit', 240.0)
        st = StatusWatcher('/formation_stabilization/status').wait(wall_timeout=120.0)
        self.assertIsNotNone(st, 'no status of the formation node')
        self.assertFalse(rospy.get_param('/use_sim_time'), 'sim:=none runs on wall time')
        agents = list(st.agents)
        base_cmd_vel = rospy.get_param('~base_cmd_vel', 'cmd_vel')
        robots = Robots(agents, rospy.get_param('~localization', ''), base_cmd_vel)
        stops = []
        rospy.Subscriber('/emergency_stop', Bool, lambda m: stops.append((time.monotonic(), m.data)))
        t0 = time.monotonic()
        while not robots.moving_after(t0) and time.monotonic() < deadline:
            time.sleep(0.05)
        self.assertTrue(robots.moving_after(t0), 'no robot was commanded to move')
        time.sleep(1.0)
        silenced = time.monotonic()
        with robots.lock:
            robots.silent.add(VICTIM)
        while not (stops and stops[-1][1]) and time.monotonic() < deadline:
            time.sleep(0.01)
        self.assertTrue(stops and stops[-1][1], 'the emergency stop did not trip')
        tripped = stops[-1][0]
        timeout = rospy.get_param('/emergency_stop/pose_timeout')
        rospy.loginfo('sim_none_check: tripped %.3f s after %s went silent (pose_timeout %.2f s)'
                      % (tripped - silenced, VICTIM, timeout))
        self.assertLess(tripped - silenced, timeout + PERIOD + MARGIN, 'tripped late')
        time.sleep(HOLD)
        late = robots.moving_after(tripped + PERIOD + MARGIN)
        self.assertEqual(late, {}, 'non-zero base commands more than %.2f s after the stop (s after it, v, w)'
                         % (PERIOD + MARGIN))
        release = rospy.ServiceProxy('/set_emergency_stop', SetBool)
        r = release(False)
        self.assertFalse(r.success, 'released with %s silent' % VICTIM)
        self.assertIn(VICTIM, r.message)
        with robots.lock:
            robots.silent.discard(VICTIM)
        time.sleep(0.5)
        r = release(False)
        self.assertTrue(r.success, r.message)
        z = np.array(positions(st), float)
        rot = algorithm.rotation_2d(st.theta)
        tol = rospy.get_param('/formation_stabilization/reached_tolerance', 0.1)
        err = math.inf
        while time.monotonic() < deadline:
            err = algorithm.shape_error(robots.positions(), z, rot)
            if err < tol:
                break
            time.sleep(0.1)
        rospy.loginfo('sim_none_check: square shape error %.3f m after the release' % err)
        self.assertLess(err, tol, 'the square was not reached after the release')
        if base_cmd_vel != 'cmd_vel':
            with robots.lock:
                stray = {a: k for a, k in robots.stray.items() if k}
            self.assertEqual(stray, {}, 'commands on cmd_vel although the bases listen on %s' % base_cmd_vel)


if __name__ == '__main__':
    rospy.init_node('sim_none_check')
    rostest.rosrun('formation_bringup', 'sim_none', SimNone)
