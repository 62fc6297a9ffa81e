#!/usr/bin/env python3
"""rostest: with a large sparse graph (test/ring200.yaml, held as CSR by the node) the formation
node's goals are equation (1) computed densely from the same configuration."""
import os
import unittest

import numpy as np
import rospy
import rostest
import yaml

from fixed_poses import FixedPoses
from formation_stabilization import algorithm

CONFIG = os.path.join(os.path.dirname(os.path.abspath(__file__)), 'ring200.yaml')


class SparseNodeTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        with open(CONFIG) as f:
            cfg = yaml.safe_load(f)
        cls.agents = cfg['agents']
        cls.a = np.array(cfg['adjacency'], float)
        cls.z = np.array(cfg['formations'][cfg['formation']], float)
        cls.h = cfg['h']
        n = len(cls.agents)
        cls.p = np.random.default_rng(3).uniform(1, 10, (n, 2))
        cls.fixture = FixedPoses(cls.agents, cls.p, period=0.5)   # well inside ~stale_timeout (2 s)

    def test_0_the_config_is_one_the_node_holds_sparse(self):
        n = len(self.agents)
        self.assertEqual(self.a.shape, (n, n))
        self.assertEqual(np.count_nonzero(self.a), 4 * n)
        self.assertTrue(algorithm.use_sparse(n, np.count_nonzero(self.a)))

    def test_1_goals_are_equation_1(self):
        a = self.a                                       # dense, whatever the node holds
        d = a.sum(axis=1)
        b = d[:, None] * self.z - a @ self.z
        expect = (1 - self.h) * self.p + (self.h / d)[:, None] * (a @ self.p + b)
        worst = self.fixture.wait_goals(expect, timeout=150.0)
        self.assertLess(worst, 1e-9, '%d of %d goals in' % (len(self.fixture.goals), len(self.agents)))

if __name__ == '__main__':
    rospy.init_node('formation_sparse_node_check')
    rostest.rosrun('formation_stabilization', 'formation_sparse_node', SparseNodeTest)
