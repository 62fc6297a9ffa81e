#!/usr/bin/env python3
"""rostest: a series run live ends with a passing summary on /scenario/events."""
import json
import time
import unittest

import rospy
import rostest
from std_msgs.msg import String


class Live(unittest.TestCase):
    def test_summary_passes(self):
        events = []
        rospy.Subscriber('/scenario/events', String, lambda m: events.append(json.loads(m.data)))
        deadline = time.monotonic() + rospy.get_param('~wall_limit', 200.0)
        while time.monotonic() < deadline:
            summary = [e for e in events if e['kind'] == 'summary']
            if summary:
                self.assertTrue(summary[0]['ok'], summary[0]['what'])
                return
            time.sleep(0.1)
        self.fail('no summary within the wall-clock limit; last event: %s' % (events[-1:] or None))


if __name__ == '__main__':
    rospy.init_node('live_check')
    rostest.rosrun('rosbag_tests', 'live', Live)
