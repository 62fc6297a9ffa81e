#!/usr/bin/env python3
"""Central against distributed mode, side by side on the same seeds: time to formation.

Two parts:
  model  ROS-free (formation_stabilization.asynchronous): equation (1) alone, 20 random starts of
         the report's square, until the shape error is below 1e-6: the central node's synchronous
         update against one agent per robot at 10 Hz from random phases, with jittered periods
         (+-50 %) and neighbour data up to 0.3 s old. Simulated seconds and updates.
  live   square.launch against square.launch distributed:=true (bench/time_to_formation.py's
         run: simulated seconds from the first update with every pose to the square held
         within 0.1 m), the two modes alternating seed by seed, so the machine's load is shared.

    /usr/bin/python3 bench/distributed.py [--seeds 6] [--rtf 5] [--no-live] [--json FILE] [extra roslaunch args]
"""
import argparse
import json
import os
import statistics
import subprocess
import sys
import time

import numpy as np

from formation_stabilization import asynchronous

HERE = os.path.dirname(os.path.abspath(__file__))
A4 = np.full((4, 4), 1.0 / 3.0) - np.eye(4) / 3.0
SQUARE = np.array([[0, 0], [0, 3], [3, 3], [3, 0]], float)
MODEL_CASES = [('central (synchronous update)', dict(phases=False)),
               ('distributed, random phases', dict()),
               ('distributed, jitter 50 %', dict(jitter=0.5)),
               ('distributed, jitter 50 %, delays up to 0.3 s', dict(jitter=0.5, max_delay=0.3))]


def model(seeds=20):
    rows = []
    for label, kw in MODEL_CASES:
        ts, us, failed = [], [], 0
        for seed in range(seeds):
            p0 = np.random.default_rng(1000 + seed).uniform(0.5, 10.5, (4, 2))
            _, t, u = asynchronous.run(p0, A4, SQUARE, 0.25, rate=10.0, seed=seed, tol=1e-6, **kw)
            if t is None:
                failed += 1
            else:
                ts.append(t)
                us.append(u / 4.0)
        rows.append({'case': label, 'seeds': seeds, 'not_converged': failed,
                     'time_median': statistics.median(ts), 'time_worst': max(ts),
                     'updates_per_agent_median': statistics.median(us)})
    return rows


def live_run(seed, rtf, extra):
    out = subprocess.run([sys.executable, os.path.join(HERE, 'time_to_formation.py'), '--one', str(seed),
                          'square.launch', str(rtf)] + extra, capture_output=True, text=True)
    vals = (out.stdout.strip().splitlines() or [''])[-1].split()
    return (float(vals[0]), float(vals[1])) if len(vals) == 2 else None


def live(seeds, rtf, extra):
    runs = {'central': [], 'distributed': []}
    for seed in range(seeds):
        for mode in ('central', 'distributed') if seed % 2 == 0 else ('distributed', 'central'):
            args = list(extra) + (['distributed:=true'] if mode == 'distributed' else [])
            r = live_run(seed, rtf, args)
            runs[mode].append(None if r is None else {'seed': seed, 'time': r[0], 'bound': r[1]})
            print('seed %2d %-11s %s' % (seed, mode, 'not reached' if r is None else
                                         '%.1f s simulated (lower bound %.1f s)' % r), flush=True)
    return runs


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--seeds', type=int, default=6)
    ap.add_argument('--rtf', type=float, default=5.0)
    ap.add_argument('--no-live', action='store_true')
    ap.add_argument('--json', metavar='FILE')
    ap.add_argument('extra', nargs='*')
    args = ap.parse_args()
    t0 = time.monotonic()
    meta = {'date': time.strftime('%Y-%m-%d %H:%M %Z'), 'cores': os.cpu_count(), 'load_before': os.getloadavg()[0],
            'command': ' '.join(['/usr/bin/python3', 'bench/distributed.py'] + sys.argv[1:])}
    lines = ['| equation (1) alone, report square, 20 starts, 10 Hz | s to 1e-6: median | worst | updates per agent | not converged |',
             '|---|---:|---:|---:|---:|']
    m = model()
    for r in m:
        lines.append('| %s | %.2f | %.2f | %.0f | %d |' % (r['case'], r['time_median'], r['time_worst'],
                                                      r['updates_per_agent_median'], r['not_converged']))
    print('\n'.join(lines), flush=True)
    result = {'bench': 'distributed', 'model': m, 'rtf': args.rtf, 'extra': args.extra}
    if not args.no_live:
        runs = live(args.seeds, args.rtf, args.extra)
        both = [(c, d) for c, d in zip(runs['central'], runs['distributed']) if c and d]
        table = ['', '| square.launch at %gx, seeds 0-%d, alternating | central | distributed | distributed / central |'
                 % (args.rtf, args.seeds - 1), '|---|---:|---:|---:|']
        if both:
            ct = [c['time'] for c, _ in both]
            dt = [d['time'] for _, d in both]
            ratio = [d / c for c, d in zip(ct, dt)]
            table += ['| time to formation, median (s simulated) | %.1f | %.1f | %.2f |'
                      % (statistics.median(ct), statistics.median(dt), statistics.median(ratio)),
                      '| worst (s) | %.1f | %.1f | %.2f (worst ratio) |' % (max(ct), max(dt), max(ratio))]
        table.append('| not reached | %d | %d | |' % (runs['central'].count(None), runs['distributed'].count(None)))
        print('\n'.join(table))
        lines += table
        result['live'] = runs
    result['markdown'] = '\n'.join(lines)
    result['wall_s'] = time.monotonic() - t0
    meta['load_after'] = os.getloadavg()[0]
    result['meta'] = meta
    if args.json:
        with open(args.json, 'w') as f:
            json.dump(result, f, indent=1)
    return 0


if __name__ == '__main__':
    sys.exit(main())
