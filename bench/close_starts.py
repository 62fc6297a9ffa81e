#!/usr/bin/env python3
"""Benchmark (by hand): the safety filter from starts with one pair already close, in the ROS-free
model of the whole loop (formation_testbed.closed_loop), to the report's line.

Run after `make build` and sourcing devel/setup.bash:
    /usr/bin/python3 bench/close_starts.py [--seeds 200] [--escape-after 1.0]
Each seed draws four turtles in [1.5, 9.5]^2 with random headings, then puts turtle3 0.6-0.9 m
from turtle2 (every pair at least 0.59 m apart), and drives the report's graph (a_ij = 1/3,
h = 0.25) to Z2 with the filter at its defaults (`--escape-after 0` turns the deadlock escape
off). It prints every run that is not reached within 60 s simulated, holds a turtle still 5 s,
or comes closer than the safety distance, then a summary: such starts are what a pose stall or
a person driving a robot leaves behind, and they are where the right swerve alone froze pairs.
"""
import argparse

import numpy as np

from formation_testbed import closed_loop
from formation_safety import DEFAULTS, SafetyFilter
from formation_testbed.closed_loop import ARENA

A = (np.ones((4, 4)) - np.eye(4)) / 3
LINE = np.array([[0, 0], [1, 1], [2, 2], [3, 3]], float)


def close_start(rng):
    """Four poses (4, 3) with turtle3 0.6-0.9 m from turtle2, every pair >= 0.59 m apart."""
    while True:
        p = np.column_stack((rng.uniform(1.5, 9.5, 4), rng.uniform(1.5, 9.5, 4), rng.uniform(-np.pi, np.pi, 4)))
        r, a = rng.uniform(0.6, 0.9), rng.uniform(-np.pi, np.pi)
        p[3, :2] = p[2, :2] + r * np.array([np.cos(a), np.sin(a)])
        d = np.hypot(*(p[:, None, :2] - p[None, :, :2]).transpose(2, 0, 1))
        np.fill_diagonal(d, np.inf)
        if d.min() >= 0.59 and (p[:, :2] > 1.0).all() and (p[:, :2] < 10.0).all():
            return p


def main():
    ap = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    ap.add_argument('--seeds', type=int, default=200)
    ap.add_argument('--escape-after', type=float, default=DEFAULTS['escape_after'])
    args = ap.parse_args()
    frozen, held, close, took = [], [], [], []
    for seed in range(args.seeds):
        r = closed_loop.run(close_start(np.random.default_rng(seed)), A, [(LINE, 0.0)],
                            safety=SafetyFilter(ARENA, escape_after=args.escape_after), step_timeout=60.0)
        if not r['reached']:
            frozen.append(seed)
        else:
            took.append(r['time'])
        if r['blocked']:
            held.append(seed)
        if r['closest'] < DEFAULTS['safety_distance']:
            close.append(seed)
        if not r['reached'] or r['blocked']:
            print('seed %d: reached %s, held %s, closest %.3f m' % (seed, r['reached'], r['blocked'][:2], r['closest']),
                  flush=True)
    print('%d seeds, escape_after %g s: not reached %d %s; a turtle held 5 s in %d %s; closer than %.2f m '
          'in %d %s (the start itself may be); time to the line median %.1f s, worst %.1f s'
          % (args.seeds, args.escape_after, len(frozen), frozen, len(held), held, DEFAULTS['safety_distance'],
             len(close), close, float(np.median(took)), max(took)))


if __name__ == '__main__':
    main()
