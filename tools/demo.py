#!/usr/bin/env python3
"""make demo: the report's square from random starts, equation (1) alone (no simulator yet)."""
import argparse
import os

import numpy as np
import yaml

from formation_stabilization import algorithm as alg, config

HERE = os.path.dirname(os.path.abspath(__file__))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument('--out', default='out')
    ap.parse_args()
    with open(os.path.join(HERE, '..', 'src', 'formation_stabilization', 'config', 'default.yaml')) as f:
        cfg = config.from_params(yaml.safe_load(f), dim=2)
    z = cfg.formations['square']
    p = np.random.default_rng(0).uniform(0, 11.088889, (cfg.n, 2))
    b = alg.b_matrix(cfg.adjacency, z)
    for step in range(60):
        err = alg.shape_error(p, z)
        print('step %2d  shape error %.3e m' % (step, err))
        if err < 1e-6:
            break
        p = alg.update(p, cfg.adjacency, b, cfg.h)
    print('square reached in %d steps of equation (1); final positions:\n%s' % (step, np.round(p, 3)))


if __name__ == '__main__':
    main()
