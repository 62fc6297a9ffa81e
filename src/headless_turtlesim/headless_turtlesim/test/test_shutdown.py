#!/usr/bin/env python3
"""rostest: SIGINT to roslaunch stops the simulator within a few seconds, also at factor 0."""
import os
import signal
import subprocess
import time
import unittest
import xmlrpc.client

import rospkg
import rospy
import rostest
from formation_common.processes import free_port, started

LAUNCH = os.path.join(rospkg.RosPack().get_path('headless_turtlesim'), 'test', 'stress.launch')
# s from SIGINT to the simulator's exit. Measured (the log line below) on this 2-core machine,
# 2026-12-17: 0.81-0.91 s quiet, 0.81-0.96 s beside two CPU burners (3 runs, 4 and 10 turtles):
# 5 s is over 5x the loaded figure.
LIMIT = 5.0


def alive(pid):
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    try:     # a zombie child of the roslaunch we reaped does not count
        with open('/proc/%d/stat' % pid) as f:
            return f.read().split(')')[-1].split()[0] != 'Z'
    except OSError:
        return False


class Shutdown(unittest.TestCase):
    def run_and_interrupt(self, count, factor, snapshot=''):
        port = free_port()
        env = dict(os.environ, ROS_MASTER_URI='http://127.0.0.1:%d' % port)
        # every way out (a failed check included) stops the whole launch: master, rosout, driver
        with started(['roslaunch', '-p', str(port), LAUNCH, 'count:=%d' % count, 'factor:=%s' % factor,
                      'snapshot:=%s' % snapshot], env=env, stdout=subprocess.DEVNULL,
                     stderr=subprocess.DEVNULL) as proc:
            self._interrupt(proc, env, count, factor)

    def _interrupt(self, proc, env, count, factor):
        master = xmlrpc.client.ServerProxy(env['ROS_MASTER_URI'])
        pid = None
        try:
            deadline = time.monotonic() + 30
            while time.monotonic() < deadline:
                try:
                    pubs = dict(master.getSystemState('/test')[2][0])
                    if '/turtle%d/pose' % (count - 1) in pubs and '/clock' in pubs:
                        code, _, uri = master.lookupNode('/test', '/turtlesim')
                        pid = xmlrpc.client.ServerProxy(uri).getPid('/test')[2]
                        break
                except (OSError, xmlrpc.client.Error, KeyError, IndexError):
                    pass
                time.sleep(0.2)
            self.assertIsNotNone(pid, 'the simulator did not come up')
            time.sleep(2.0)                   # let it run flat out, driven, for a while
            self.assertTrue(alive(pid))
            t0 = time.monotonic()
            proc.send_signal(signal.SIGINT)
            while alive(pid) and time.monotonic() - t0 < 20:
                time.sleep(0.05)
            took = time.monotonic() - t0
            self.assertFalse(alive(pid), 'simulator still running 20 s after SIGINT')
            rospy.loginfo('shutdown: %d turtles at factor %s stopped %.2f s after SIGINT' % (count, factor, took))
            # the wall bound is the point here: LIMIT is over 3x the slowest stop seen beside two
            # CPU burners (see LIMIT)
            self.assertLess(took, LIMIT, 'simulator took %.1f s to stop' % took)
            proc.wait(timeout=20)
        finally:
            if pid and alive(pid):
                os.kill(pid, signal.SIGKILL)

    def test_sigint_flat_out_with_ten_turtles(self):
        path = '/tmp/headless_turtlesim_exit_%d.png' % os.getpid()
        if os.path.exists(path):
            os.remove(path)
        self.run_and_interrupt(10, 0.0, path)
        with open(path, 'rb') as f:            # ~snapshot_on_exit wrote the canvas on the way out
            self.assertEqual(f.read(8), b'\x89PNG\r\n\x1a\n')
        os.remove(path)

    def test_sigint_at_real_time(self):
        self.run_and_interrupt(4, 1.0)


if __name__ == '__main__':
    rospy.init_node('test_shutdown')
    rostest.rosrun('headless_turtlesim', 'shutdown', Shutdown)
