#!/usr/bin/env python3
"""rostest: turtlesim's topics, services, params, kinematics, timeout, clamping, pens and snapshot."""
import math
import os
import struct
import threading
import time
import unittest
import zlib

import rospy
import rostest
import rostopic
from geometry_msgs.msg import Twist
from std_srvs.srv import Empty, Trigger
from turtlesim.msg import Color, Pose
from turtlesim.srv import Kill, SetPen, Spawn, TeleportAbsolute, TeleportRelative
from headless_turtlesim.kinematics import WORLD

W = WORLD
C = W / 2
PI = 3.14159265
MD5 = {'turtlesim/Pose': '863b248d5016ca62ea2e895ae5265cf9',
       'turtlesim/Color': '353891e354491c51aabe32df673fb446',
       'turtlesim/Spawn': '0b2d2e872a8e2887d5ed626f2bf2c561',
       'turtlesim/Kill': 'c1f3d28f1b044c871e6eff2e9fc3c667',
       'turtlesim/SetPen': '9f452acce566bf0c0954594f69a8e41b',
       'turtlesim/TeleportAbsolute': 'a130bc60ee6513855dc62ea83fcc5b20',
       'turtlesim/TeleportRelative': '9d5c2dcd348ac8f76ce2a4307bd63a13'}


class Recorder:
    """Keeps every message of a topic with its wall arrival time."""

    def __init__(self, topic, cls):
        self.msgs, self.lock = [], threading.Lock()
        self.sub = rospy.Subscriber(topic, cls, self._cb)

    def _cb(self, m):
        with self.lock:
            self.msgs.append((time.monotonic(), m))

    def wait(self, n=1, timeout=10.0):
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            with self.lock:
                if len(self.msgs) >= n:
                    return self.msgs[-1][1]
            time.sleep(0.01)
        raise AssertionError('no message on %s' % self.sub.name)

    def since(self, t):
        with self.lock:
            return [m for (ts, m) in self.msgs if ts >= t]

    def settle(self, n=3, timeout=10.0):
        """The latest message once ``n`` have arrived after this call: the simulator publishes
        a pose every tick, so a request queued before the call (a teleport, applied at the next
        tick) is in every one after the first. By messages, not a sleep: a fixed 0.15 s saw the
        pose before a teleport on a machine loaded by four test suites at once."""
        t0 = time.monotonic()
        deadline = t0 + timeout
        while time.monotonic() < deadline:
            got = self.since(t0)
            if len(got) >= n:
                return got[-1]
            time.sleep(0.005)
        raise AssertionError('fewer than %d messages on %s in %g s' % (n, self.sub.name, timeout))


def expected(p, vx, vy, w, steps=1):
    """turtlesim's pose `steps` ticks after p: heading first, then position on the new heading."""
    x, y, th = p.x, p.y, p.theta
    for _ in range(steps):
        th = th + w * 0.016
        th -= 2 * PI * math.floor((th + PI) / (2 * PI))
        x += (math.cos(th) * vx - math.sin(th) * vy) * 0.016
        y += (math.sin(th) * vx + math.cos(th) * vy) * 0.016
    return x, y, th


class Interface(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        for s in ['/spawn', '/kill', '/clear', '/reset', '/turtlesim/snapshot']:
            rospy.wait_for_service(s, timeout=20)

    def setUp(self):
        rospy.ServiceProxy('/reset', Empty)()
        rospy.wait_for_service('/turtle1/set_pen', timeout=20)
        self.pose = Recorder('/turtle1/pose', Pose)
        self.pose.wait()
        self.cmd = rospy.Publisher('/turtle1/cmd_vel', Twist, queue_size=1)

    def tearDown(self):
        self.pose.sub.unregister()
        self.cmd.unregister()

    def drive(self, vx, w, seconds, vy=0.0):
        tw = Twist()
        tw.linear.x, tw.linear.y, tw.angular.z = vx, vy, w
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            self.cmd.publish(tw)
            time.sleep(0.05)

    def wait_subscribed(self):
        deadline = time.monotonic() + 5
        while self.cmd.get_num_connections() == 0 and time.monotonic() < deadline:
            time.sleep(0.01)

    def test_types_and_md5s(self):
        for topic, t in [('/turtle1/pose', 'turtlesim/Pose'), ('/turtle1/color_sensor', 'turtlesim/Color')]:
            cls, _, _ = rostopic.get_topic_class(topic)
            self.assertEqual((cls._type, cls._md5sum), (t, MD5[t]))
        import rosservice
        for srv, t in [('/spawn', 'turtlesim/Spawn'), ('/kill', 'turtlesim/Kill'),
                       ('/turtle1/set_pen', 'turtlesim/SetPen'),
                       ('/turtle1/teleport_absolute', 'turtlesim/TeleportAbsolute'),
                       ('/turtle1/teleport_relative', 'turtlesim/TeleportRelative'),
                       ('/clear', 'std_srvs/Empty'), ('/reset', 'std_srvs/Empty'),
                       ('/turtlesim/snapshot', 'std_srvs/Trigger')]:
            self.assertEqual(rosservice.get_service_type(srv), t)
            cls = rosservice.get_service_class_by_name(srv)
            if t in MD5:
                self.assertEqual(cls._md5sum, MD5[t])
        self.assertEqual(rostopic.get_topic_type('/turtle1/cmd_vel')[0], 'geometry_msgs/Twist')

    def test_background_params(self):
        self.assertEqual(rospy.get_param('/turtlesim/background_r'), 69)
        self.assertEqual(rospy.get_param('/turtlesim/background_g'), 100)   # kept: it was set
        self.assertEqual(rospy.get_param('/turtlesim/background_b'), 255)

    def test_start_pose(self):
        p = self.pose.wait()
        self.assertAlmostEqual(p.x, 5.544445, places=5)
        self.assertAlmostEqual(p.y, 5.544445, places=5)
        self.assertEqual((p.theta, p.linear_velocity, p.angular_velocity), (0.0, 0.0, 0.0))

    def test_poses_follow_kinematics_and_wall_timeout(self):
        self.wait_subscribed()
        t0 = time.monotonic()
        self.drive(1.5, -0.7, 1.0, vy=0.4)
        t_last = time.monotonic()
        time.sleep(1.4)
        poses = self.pose.since(t0)
        moving = [p for p in poses if abs(p.angular_velocity + 0.7) < 1e-6]
        self.assertGreater(len(moving), 40)
        # On wall time the publisher keeps turtlesim's queue of 1, so a loaded machine loses
        # poses: a pair of consecutive messages may be n > 1 steps apart. Every pair must be
        # the kinematics of some whole number of steps; most must be one step.
        worst, dropped = 0.0, 0
        for a, b in zip(moving, moving[1:]):
            errs = []
            for n in range(1, 11):
                ex, ey, eth = expected(a, 1.5, 0.4, -0.7, n)
                errs.append(max(abs(b.x - ex), abs(b.y - ey), abs(b.theta - eth)))
            dropped += errs[0] > 1e-5
            worst = max(worst, min(errs))
        self.assertLess(worst, 1e-5)
        self.assertLessEqual(dropped, len(moving) // 2, 'most poses lost: %d of %d' % (dropped, len(moving)))
        self.assertAlmostEqual(moving[-1].linear_velocity, math.hypot(1.5, 0.4), places=5)
        # about 1 s of wall time after the last command the turtle stops, and stays stopped
        stop = [ts for ts, p in self.pose.msgs if ts > t_last and p.linear_velocity == 0.0]
        self.assertTrue(stop, 'turtle never stopped')
        self.assertGreater(stop[0] - t_last, 0.85)
        self.assertLess(stop[0] - t_last, 1.3)
        last = self.pose.wait()
        self.assertEqual((last.linear_velocity, last.angular_velocity), (0.0, 0.0))

    def test_pose_every_tick(self):
        t0 = time.monotonic()
        time.sleep(1.0)
        n = len(self.pose.since(t0))
        self.assertGreater(n, 50)     # 62.5 Hz, less on a loaded machine
        self.assertLess(n, 70)

    def test_spawn_and_kill(self):
        spawn, kill = rospy.ServiceProxy('/spawn', Spawn), rospy.ServiceProxy('/kill', Kill)
        self.assertEqual(spawn(2.0, 3.0, 0.5, 'alice').name, 'alice')
        p = rospy.wait_for_message('/alice/pose', Pose, timeout=20)
        self.assertAlmostEqual(p.x, 2.0, places=5)
        self.assertAlmostEqual(p.y, 3.0, places=5)
        self.assertAlmostEqual(p.theta, 0.5, places=6)
        self.assertEqual(spawn(1.0, 1.0, 0.0, '').name, 'turtle2')
        for bad in ['alice', 'turtle1', 'has space', '9lives']:
            with self.assertRaises(rospy.ServiceException, msg=bad):
                spawn(1.0, 1.0, 0.0, bad)
        for x, y, th in [(float('nan'), 1.0, 0.0), (1.0, float('inf'), 0.0), (1.0, 1.0, 1e30)]:
            with self.assertRaises(rospy.ServiceException):
                spawn(x, y, th, 'nan_turtle')
        kill('turtle2')
        self.assertEqual(spawn(1.0, 1.0, 0.0, '').name, 'turtle3')   # the counter is not reused
        with self.assertRaises(rospy.ServiceException):
            kill('turtle2')
        with self.assertRaises(rospy.ServiceException):
            kill('nobody')
        deadline = time.monotonic() + 5
        while '/turtle2/pose' in [t for t, _ in rospy.get_published_topics()]:
            self.assertLess(time.monotonic(), deadline, '/turtle2/pose still advertised after kill')
            time.sleep(0.1)
        # reset removes every turtle and starts again with turtle1 at the centre
        rospy.ServiceProxy('/reset', Empty)()
        self.assertEqual(spawn(1.0, 1.0, 0.0, '').name, 'turtle2')
        with self.assertRaises(rospy.ServiceException):
            kill('alice')

    def test_teleports_queued_and_clamped(self):
        ta = rospy.ServiceProxy('/turtle1/teleport_absolute', TeleportAbsolute)
        tr = rospy.ServiceProxy('/turtle1/teleport_relative', TeleportRelative)
        ta(2.0, 3.0, 4.0)                       # theta normalised before it is published
        p = self.pose.settle()
        self.assertAlmostEqual(p.x, 2.0, places=5)
        self.assertAlmostEqual(p.theta, 4.0 - 2 * PI, places=5)
        ta(2.0, 3.0, 0.0)
        tr(1.0, PI / 2)
        p = self.pose.settle()
        self.assertAlmostEqual(p.x, 2.0, places=4)
        self.assertAlmostEqual(p.y, 4.0, places=4)
        ta(20.0, -5.0, 0.0)                     # clamped at the next tick, with the wall warning
        p = self.pose.settle()
        self.assertEqual((p.x, p.y), (float(W), 0.0))
        ta(3.0, 50.0, 0.0)
        self.assertAlmostEqual(self.pose.settle().y, W, places=5)
        for args in [(float('nan'), 1.0, 0.0), (1.0, 1.0, float('inf'))]:
            with self.assertRaises(rospy.ServiceException):
                ta(*args)
        with self.assertRaises(rospy.ServiceException):
            tr(float('nan'), 0.0)
        p = self.pose.settle()
        self.assertTrue(all(math.isfinite(v) for v in (p.x, p.y, p.theta)))

    def test_driving_into_the_wall_clamps(self):
        rospy.ServiceProxy('/turtle1/teleport_absolute', TeleportAbsolute)(10.9, 2.0, 0.0)
        self.pose.settle()
        self.wait_subscribed()
        self.drive(2.0, 0.0, 0.5)
        p = self.pose.wait()
        self.assertAlmostEqual(p.x, W, places=5)
        self.assertAlmostEqual(p.y, 2.0, places=5)

    def test_bad_cmd_vel_is_ignored(self):
        self.wait_subscribed()
        for v in (float('nan'), float('inf'), 1e30):
            self.drive(v, 0.0, 0.2)
            p = self.pose.settle()
            self.assertTrue(all(math.isfinite(x) for x in (p.x, p.y, p.theta, p.linear_velocity)))
            self.assertEqual(p.linear_velocity, 0.0)

    def test_pen_and_color_sensor(self):
        color = Recorder('/turtle1/color_sensor', Color)
        c = color.wait()
        self.assertEqual((c.r, c.g, c.b), (69, 100, 255))     # ~background_g=100 from the launch
        self.wait_subscribed()
        self.drive(1.0, 0.0, 0.5)
        c = color.settle()
        self.assertEqual((c.r, c.g, c.b), (179, 184, 255))     # the default pen, under the turtle
        rospy.ServiceProxy('/turtle1/set_pen', SetPen)(255, 0, 0, 5, 0)
        self.drive(1.0, 0.0, 0.5)
        c = color.settle()
        self.assertEqual((c.r, c.g, c.b), (255, 0, 0))
        rospy.ServiceProxy('/turtle1/set_pen', SetPen)(0, 255, 0, 3, 1)   # off
        rospy.ServiceProxy('/turtle1/teleport_absolute', TeleportAbsolute)(1.0, 1.0, 0.0)
        self.drive(1.0, 0.0, 0.4)
        c = color.settle()
        self.assertEqual((c.r, c.g, c.b), (69, 100, 255))
        rospy.set_param('/turtlesim/background_b', 0)      # read only on clear
        time.sleep(0.1)
        self.assertEqual(color.wait().b, 255)
        rospy.ServiceProxy('/clear', Empty)()
        c = color.settle()
        self.assertEqual((c.r, c.g, c.b), (69, 100, 0))
        rospy.set_param('/turtlesim/background_b', 255)
        rospy.ServiceProxy('/clear', Empty)()
        color.sub.unregister()

    def test_snapshot_png_with_trail(self):
        path = '/tmp/headless_turtlesim_rostest.png'
        if os.path.exists(path):
            os.remove(path)
        self.wait_subscribed()
        self.drive(2.0, 0.0, 1.0)
        res = rospy.ServiceProxy('/turtlesim/snapshot', Trigger)()
        self.assertTrue(res.success, res.message)
        self.assertEqual(res.message, path)
        data = open(path, 'rb').read()
        self.assertEqual(data[:8], b'\x89PNG\r\n\x1a\n')
        self.assertEqual(struct.unpack('>IIBB', data[16:26]), (500, 500, 8, 2))
        pos, idat = 8, b''
        while pos < len(data):
            n, = struct.unpack('>I', data[pos:pos + 4])
            if data[pos + 4:pos + 8] == b'IDAT':
                idat += data[pos + 8:pos + 8 + n]
            pos += 12 + n
        raw = zlib.decompress(idat)
        row = raw[250 * 1501 + 1:251 * 1501]          # pixel row 250 is y = 5.5444 m, the trail
        px = [tuple(row[3 * i:3 * i + 3]) for i in range(500)]
        self.assertEqual(px[260], (179, 184, 255))          # the pen trail, behind the turtle
        self.assertEqual(px[100], (69, 100, 255))           # background


if __name__ == '__main__':
    rospy.init_node('test_interface')
    rostest.rosrun('headless_turtlesim', 'interface', Interface)
