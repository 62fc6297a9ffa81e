#!/usr/bin/env python3
"""rostest: the recorded bag of one series shows its outcome (rosbag_tests.outcomes.check)."""
import unittest

import rospy
import rostest

from rosbag_tests.bags import SeriesBag
from rosbag_tests.outcomes import check


class Outcome(unittest.TestCase):
    def test_outcome(self):
        bag = SeriesBag(rospy.get_param('~bag'))
        self.assertEqual(check(bag), [])


if __name__ == '__main__':
    rospy.init_node('outcome_check')
    rostest.rosrun('rosbag_tests', 'outcome', Outcome)
