#!/usr/bin/env python3
"""Benchmark: how far apart a formation's slots must be for the safety filter to let a team reach it.

    /usr/bin/python3 bench/spacing.py [--turtles 20] [--seeds 8] [--spacings 0.94,1.10,1.25]
                                      [--filters robot] [--jobs 2] [--out bench/spacing.md]

On the ROS-free model of the loop (formation_testbed.closed_loop, as bench/safety.py): ``--turtles``
turtles spawned as spawn_agents does (seed k: random poses 1 m apart), the complete graph
(a_ij = 1/(n-1)), to a circle whose neighbouring slots are S apart (radius n S / 2 pi) for each
S of ``--spacings``; each start run without a filter and with each of ``--filters`` (robot: one
per robot, formation_safety.decentralized; central: formation_safety.central), filter defaults.
A step not reached in 120 s simulated counts as not reached, as in bench/safety.py.

Why: the formation node refuses slots closer than the safety distance and warns of slots under
twice it (formation_stabilization.config.spacing_problem); this measures what that warning is
about. Prints a markdown table and writes it to ``--out``.
"""
import argparse
import math
import os
import sys
import time
from multiprocessing import Pool

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)

import safety as bench_safety  # noqa: E402  (bench/safety.py: complete(), make_filter())
from formation_safety.defaults import DEFAULTS  # noqa: E402
from formation_testbed import closed_loop  # noqa: E402
from formation_testbed.placement import spawn_poses  # noqa: E402

STEP_TIMEOUT = 120.0


def circle(n, spacing):
    ang = 2 * math.pi * np.arange(n) / n
    return (n * spacing / (2 * math.pi)) * np.column_stack((np.cos(ang), np.sin(ang)))


def one(job):
    n, spacing, seed, kind = job
    start = np.array(spawn_poses(n, seed))
    flt = None if kind == 'off' else bench_safety.make_filter(kind, n)
    t = time.perf_counter()
    r = closed_loop.run(start, bench_safety.complete(n), [(circle(n, spacing).tolist(), 0.0)], safety=flt,
                        step_timeout=STEP_TIMEOUT)
    return job, dict(reached=r['reached'], time=r['time'], closest=r['closest'], wall=r['wall'],
                     blocked=len(r['blocked']), stopped=r['stopped'], cpu=time.perf_counter() - t)


def table(n, spacings, filters, seeds, res):
    distance = DEFAULTS['safety_distance']
    head = ['slots apart (m)', 'radius (m)', 'without: reached', 'without: time (s), median']
    names = {'robot': 'per robot', 'central': 'central'}
    for k in filters:
        head += ['%s: reached' % names[k], '%s: time over the unfiltered, median / worst' % names[k],
                 '%s: closest approach, min (m)' % names[k], '%s: runs under %.2f m' % (names[k], distance)]
    lines = ['| ' + ' | '.join(head) + ' |', '|' + '---|' * len(head)]
    for s in spacings:
        off = [res[(n, s, k, 'off')] for k in range(seeds)]
        row = ['%.2f' % s, '%.2f' % (n * s / (2 * math.pi)), '%d / %d' % (sum(r['reached'] for r in off), seeds),
               '%.1f' % np.median([r['time'] for r in off if r['reached']] or [math.nan])]
        for kind in filters:
            rs = [res[(n, s, k, kind)] for k in range(seeds)]
            ratio = [r['time'] / o['time'] for r, o in zip(rs, off) if r['reached'] and o['reached']]
            row += ['%d / %d' % (sum(r['reached'] for r in rs), seeds),
                    ('%.2f / %.2f' % (np.median(ratio), max(ratio))) if ratio else '-',
                    '%.2f' % min(r['closest'] for r in rs),
                    '%d' % sum(r['closest'] < distance for r in rs)]
        lines.append('| ' + ' | '.join(row) + ' |')
    return '\n'.join(lines)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    ap.add_argument('--turtles', type=int, default=20)
    ap.add_argument('--seeds', type=int, default=8)
    ap.add_argument('--spacings', default='0.94,1.10,1.25')
    ap.add_argument('--filters', default='robot')
    ap.add_argument('--jobs', type=int, default=2)
    ap.add_argument('--out', default=os.path.join(HERE, 'spacing.md'))
    args = ap.parse_args()
    spacings = [float(s) for s in args.spacings.split(',')]
    filters = [f for f in args.filters.split(',') if f]
    n = args.turtles
    jobs = [(n, s, k, kind) for s in spacings for k in range(args.seeds) for kind in ['off'] + filters]
    t0, started, load0 = time.monotonic(), time.strftime('%Y-%m-%d %H:%M %Z'), os.getloadavg()[0]
    with Pool(args.jobs) as pool:
        res = dict(pool.imap_unordered(one, jobs))
    md = ('Produced on %s (%d cores, load average %.1f at the start) by `/usr/bin/python3 bench/spacing.py '
          '--turtles %d --seeds %d --spacings %s --filters %s` in %.0f s: %d turtles spawned as spawn_agents '
          'does (seeds 0-%d), the complete graph, to a circle whose neighbouring slots are that far apart; '
          'the model of the loop (formation_testbed.closed_loop), filter defaults (safety distance %.2f m), '
          '%.0f s simulated before a run counts as not reached.\n\n'
          % (started, os.cpu_count(), load0, n, args.seeds, args.spacings, args.filters, time.monotonic() - t0,
             n, args.seeds - 1, DEFAULTS['safety_distance'], STEP_TIMEOUT)
          + table(n, spacings, filters, args.seeds, res) + '\n')
    print(md)
    with open(args.out, 'w') as f:
        f.write(md)


if __name__ == '__main__':
    main()
