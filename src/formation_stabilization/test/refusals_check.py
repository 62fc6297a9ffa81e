#!/usr/bin/env python3
"""rostest: every bad configuration of the contract makes the node exit non-zero at start-up
with a fatal message that names the parameter."""
import contextlib
import os
import subprocess
import sys
import unittest

import rospy
import rostest
from formation_common.processes import started

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from bad_configs import bad_configs  # noqa: E402


class RefusalTest(unittest.TestCase):
    def test_every_bad_configuration_is_refused(self):
        cases = list(bad_configs())
        for start in range(0, len(cases), 6):  # a few nodes at a time: two cores
            with contextlib.ExitStack() as nodes:   # every node of the batch stopped on every way out
                batch = []
                for k, (case, cfg, param) in enumerate(cases[start:start + 6], start):
                    rospy.set_param('/bad_config_%d' % k, cfg)
                    batch.append((case, param, nodes.enter_context(started(
                        ['rosrun', 'formation_stabilization', 'formation_stabilization_node', '__name:=bad_config_%d' % k],
                        interrupt=False, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True))))
                self._collect(batch)

    def _collect(self, batch):
        for case, param, p in batch:
            try:
                out, _ = p.communicate(timeout=120)   # a bound for a node that never exits; start-up on a loaded machine took over 30 s
            except subprocess.TimeoutExpired:
                self.fail('%s: the node did not exit (it accepted the configuration)' % case)
            with self.subTest(case=case):
                self.assertNotEqual(p.returncode, 0, '%s: exit status 0\n%s' % (case, out))
                self.assertIn('FATAL', out, case)
                self.assertIn(param + ':', out, '%s: message does not name %s\n%s' % (case, param, out))


if __name__ == '__main__':
    rospy.init_node('formation_refusals_check')
    rostest.rosrun('formation_stabilization', 'formation_refusals', RefusalTest)
