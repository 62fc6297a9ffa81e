#!/usr/bin/env python3
"""rostest: robot poses that lag a fast simulated clock are not silence; a stream that stops is.

The check owns /clock (use_sim_time) and advances it 0.5 s every 10 ms of wall time (50x), as
the headless simulator does while nothing paces it (real_time_factor 0, a team still starting
up). It sends the four robot poses every 0.1 s of wall time, each stamped with the ROS time it
is sent at, as pose_conv stamps them: 5 s of ROS time apart, past the node's 2 s stale_timeout,
although no stream ever stops. Before formation_common.silence the node named them silent and
stopped its goals again and again (what the 50- and 100-turtle runs showed as turtle1's
"stall": the one turtle that exists from the simulator's start, while the others were spawned).
Then one stream really stops for 3.5 s of wall time: that robot is named silent and the goals
stop, and the reminder of it is throttled in wall time, not in the fast clock's time
(formation_common.throttle); it speaks again and they resume."""
import threading
import time
import unittest

import rospy
import rostest
from geometry_msgs.msg import PoseStamped
from rosgraph_msgs.msg import Clock, Log

from formation_msgs.msg import FormationStatus

AGENTS = ['turtle0', 'turtle1', 'turtle2', 'turtle3']
START = [(1.0, 2.0), (8.5, 1.5), (6.0, 9.0), (2.5, 7.0)]
CLOCK_STEP, CLOCK_WALL = 0.5, 0.01      # s of ROS time per /clock, wall s between them: 50x
POSE_WALL = 0.1                          # wall s between poses: 5 s of ROS time
STALL = 'no robot_pose for more than'
REPEAT = 'goals stopped: silent agents'   # the node's throttled reminder while a robot is silent


class FastClock(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.lock = threading.Lock()
        cls.now = rospy.Time(1.0)
        cls.quiet = set()                # agents whose stream is stopped
        cls.statuses, cls.logs, cls.goals = [], [], []
        cls.clock = rospy.Publisher('/clock', Clock, queue_size=10)
        cls.pubs = [rospy.Publisher('/%s/robot_pose' % a, PoseStamped, queue_size=10) for a in AGENTS]
        rospy.Subscriber('/formation_stabilization/status', FormationStatus,
                         lambda m: cls._keep(cls.statuses, (time.monotonic(), list(m.silent), m.started.to_sec())))
        cls.rosout = rospy.Subscriber('/rosout', Log, lambda m: cls._keep(cls.logs, (time.monotonic(), m.level, m.msg)))
        rospy.Subscriber('/turtle0/goal', PoseStamped, lambda m: cls._keep(cls.goals, (time.monotonic(),)))
        deadline = time.monotonic() + 10.0   # the node's log reaches us only once connected
        while cls.rosout.get_num_connections() == 0 and time.monotonic() < deadline:
            time.sleep(0.05)
        cls.running = True
        threading.Thread(target=cls._run_clock, daemon=True).start()
        threading.Thread(target=cls._run_poses, daemon=True).start()

    @classmethod
    def tearDownClass(cls):
        cls.running = False

    @classmethod
    def _keep(cls, where, item):
        with cls.lock:
            where.append(item)

    @classmethod
    def _run_clock(cls):
        while cls.running and not rospy.is_shutdown():
            with cls.lock:
                cls.now += rospy.Duration(CLOCK_STEP)
                now = cls.now
            cls.clock.publish(Clock(clock=now))
            time.sleep(CLOCK_WALL)

    @classmethod
    def _run_poses(cls):
        while cls.running and not rospy.is_shutdown():
            with cls.lock:
                now, quiet = cls.now, set(cls.quiet)
            for a, pub, (x, y) in zip(AGENTS, cls.pubs, START):
                if a not in quiet:
                    m = PoseStamped()
                    m.header.stamp, m.header.frame_id = now, 'world'
                    m.pose.position.x, m.pose.position.y = x, y
                    m.pose.orientation.w = 1.0
                    pub.publish(m)
            time.sleep(POSE_WALL)

    def since(self, what, t0):
        """The items of ``what`` (statuses, logs or goals, each led by its wall time) since ``t0``."""
        with self.lock:
            return [x for x in what if x[0] >= t0]

    def wait_for(self, cond, timeout, what):
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline and not rospy.is_shutdown():
            if cond():
                return
            time.sleep(0.05)
        self.fail('not within %.0f wall s: %s' % (timeout, what))

    def test_lagging_poses_are_not_silence_and_a_stopped_stream_is(self):
        # the formation starts (every pose in), and goals keep coming
        self.wait_for(lambda: any(s[2] > 0 for s in self.since(self.statuses, 0.0)), 30.0, 'the formation started')
        t0 = time.monotonic()
        time.sleep(6.0)                  # 300 s of ROS time, the poses 5 s of it apart
        statuses = self.since(self.statuses, t0)
        named = [s for s in statuses if s[1]]
        stalls = [m for _, _, m in self.since(self.logs, t0) if STALL in m]
        self.assertTrue(statuses, 'no status in 6 s')
        self.assertEqual(len(named), 0, '%d of %d statuses named robots silent while every stream sends (they '
                         'only lag the clock), the first: %s' % (len(named), len(statuses), named[:1]))
        self.assertEqual(len(stalls), 0, 'silence warned %d times while every stream sends: %s' % (len(stalls), stalls[:1]))
        self.assertGreater(len(self.since(self.goals, t0)), 20, 'goals stopped while every stream sends')
        with self.lock:
            self.quiet.add('turtle2')     # a stream that stops: silent within 2 s of wall time and a tick
        t1 = time.monotonic()
        try:
            self.wait_for(lambda: any(s[1] == ['turtle2'] for s in self.since(self.statuses, t1)), 10.0,
                          'turtle2 named silent after its stream stopped')
            self.assertGreaterEqual(time.monotonic() - t1, 1.9, 'named silent before 2 s of wall time')
            self.wait_for(lambda: any(STALL in m and 'turtle2' in m for _, _, m in self.since(self.logs, t1)), 10.0,
                          'a warning naming turtle2')
            stopped = time.monotonic()
            time.sleep(1.0)
            self.assertLessEqual(len(self.since(self.goals, stopped + 0.2)), 1, 'goals kept coming with turtle2 silent')
            # the repeat of that warning is throttled to 5 s of wall time, not of the 50x clock
            # (rospy's logwarn_throttle: ten a wall second)
            repeats = [m for _, _, m in self.since(self.logs, t1) if REPEAT in m]
            took = time.monotonic() - t1
            self.assertLessEqual(len(repeats), 1 + took / 5.0, '"%s" %d times in %.1f wall s: throttled in ROS '
                                 'time' % (REPEAT, len(repeats), took))
        finally:
            with self.lock:
                self.quiet.clear()
        t2 = time.monotonic()
        self.wait_for(lambda: any(s[1] == [] for s in self.since(self.statuses, t2)), 10.0, 'turtle2 back')
        self.wait_for(lambda: len(self.since(self.goals, t2)) > 5, 10.0, 'goals resumed')


if __name__ == '__main__':
    rospy.init_node('fast_clock_check')
    rostest.rosrun('formation_stabilization', 'formation_fast_clock', FastClock)
