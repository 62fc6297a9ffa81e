#!/usr/bin/env python3
"""rostest: a series run live ends with a passing summary on /scenario/events."""
import unittest

import rospy
import rostest

from formation_common.status import wait_summary


class Live(unittest.TestCase):
    def test_summary_passes(self):
        summary, last = wait_summary(rospy.get_param('~wall_limit', 200.0), '/scenario/events')
        self.assertIsNotNone(summary, 'no summary within the wall-clock limit; last event: %s' % last)
        self.assertTrue(summary.ok, summary.what)


if __name__ == '__main__':
    rospy.init_node('live_check')
    rostest.rosrun('rosbag_tests', 'live', Live)
