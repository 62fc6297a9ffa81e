#!/usr/bin/env python3
"""Iterations of equation (1) to a shape error below 1e-6 from random starts, at the report's
h = 0.25 and at the h that minimises the contraction, for the report's graph and a few others.

Run after sourcing devel/setup.bash: /usr/bin/python3 bench/convergence.py [--starts 100] [--json FILE]
(--json also writes the figures there, for bench/run_all.py.)
"""
import argparse
import json
import os
import sys

import numpy as np
import yaml

from formation_stabilization import algorithm as alg, config
from headless_turtlesim.kinematics import WORLD

HERE = os.path.dirname(os.path.abspath(__file__))
DEFAULT = os.path.join(HERE, '..', 'src', 'formation_bringup', 'config', 'default.yaml')


def graphs(report):
    n = 4
    ring = np.zeros((n, n))
    dring = np.zeros((n, n))
    path = np.zeros((n, n))
    for i in range(n):
        ring[i, (i + 1) % n] = ring[i, (i - 1) % n] = 1
        dring[i, (i + 1) % n] = 1
    for i in range(n - 1):
        path[i, i + 1] = path[i + 1, i] = 1
    return [('report (complete, 1/3)', report), ('undirected ring', ring), ('path', path), ('directed ring', dring)]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--starts', type=int, default=100)
    ap.add_argument('--seed', type=int, default=0)
    ap.add_argument('--json', metavar='FILE', help='also write the figures there')
    args = ap.parse_args()
    with open(DEFAULT) as f:
        cfg = config.from_params(yaml.safe_load(f), dim=2)
    rng = np.random.default_rng(args.seed)
    lines = ['| graph | formation | h | contraction per step | iterations to 1e-6: median | max |',
             '|---|---|---|---|---|---|']
    rows = []
    for gname, a in graphs(cfg.adjacency):
        h_best = alg.optimal_h(a).h
        for fname, z in sorted(cfg.formations.items()):
            for h in (cfg.h, h_best):
                steps = []
                for _ in range(args.starts):
                    _, k = alg.iterate(rng.uniform(0, WORLD, (cfg.n, 2)), a, z, h, tol=1e-6)
                    steps.append(k)
                rows.append({'graph': gname, 'formation': fname, 'h': h, 'contraction': alg.contraction(a, h),
                             'iterations_median': float(np.median(steps)), 'iterations_max': int(max(steps))})
                lines.append('| %s | %s | %.3f | %.3f | %d | %d |' % (
                    gname, fname, h, rows[-1]['contraction'], rows[-1]['iterations_median'], max(steps)))
    print('\n'.join(lines))
    if args.json:
        with open(args.json, 'w') as f:
            json.dump({'bench': 'convergence', 'starts': args.starts, 'rows': rows,
                       'markdown': '\n'.join(lines)}, f, indent=1)
    return 0


if __name__ == '__main__':
    sys.exit(main())
