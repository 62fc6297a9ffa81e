#!/usr/bin/env python3
"""rostest: the recorded bag of one series shows its outcome (rosbag_tests.outcomes.check)."""
import unittest

import rospy
import rostest
from formation_common.processes import run

from rosbag_tests.bags import SeriesBag
from rosbag_tests.outcomes import check


class Outcome(unittest.TestCase):
    def test_outcome(self):
        bag = SeriesBag(rospy.get_param('~bag'))
        self.assertEqual(check(bag), [])

    def test_bag_is_complete(self):
        path = rospy.get_param('~bag')
        r = run(['rosbag', 'check', path], timeout=120.0, capture_output=True, text=True)
        self.assertEqual(r.returncode, 0, r.stdout + r.stderr)


if __name__ == '__main__':
    rospy.init_node('outcome_check')
    rostest.rosrun('rosbag_tests', 'outcome', Outcome)
