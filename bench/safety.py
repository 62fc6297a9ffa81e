#!/usr/bin/env python3
"""Benchmark of the safety filter on the ROS-free model of the loop, with and without it.

    /usr/bin/python3 bench/safety.py [--runs 200] [--jobs 2] [--out bench/safety.md] [--picture bench/safety.png]
                                     [--log FILE] [--max-wall S]

Scenarios (each from --runs seeded random starts, run once without and once with the filter):
  series1  the report's four turtles, spawned as spawn_agents does (seed k), square then line
  series3  the same spawns, line then the line rotated 90 degrees counter-clockwise
  swap8    eight turtles on a circle of radius 3 m about the world's centre (random rotation,
           positions jittered by up to 0.1 m, random headings) that swap to the opposite side
           (config/swap8.yaml)
It writes a markdown table (--out), a picture of one swap8 crossing with and without the filter
(--picture), and the cost per QP of cvxopt and scipy (SLSQP) on the same problems.
--log FILE appends every finished run to FILE (one JSON line each) and skips the runs already in
it, so an interrupted benchmark can be continued; --max-wall S stops starting runs after S seconds
and writes the table of the runs done (the table says how many of each).
Needs the workspace's modules on the path: source devel/setup.bash (or make bench).
"""
import argparse
import json
import math
import os
import sys
import time
from multiprocessing import Pool

import numpy as np
import yaml

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)

import formation_safety as safety  # noqa: E402
from formation_safety import qp  # noqa: E402
from formation_testbed.closed_loop import ARENA  # noqa: E402
from formation_testbed import closed_loop  # noqa: E402
from formation_testbed.placement import spawn_poses  # noqa: E402
from headless_turtlesim.kinematics import CENTER  # noqa: E402

CONFIG = os.path.join(ROOT, 'src', 'formation_bringup', 'config')


def load(name):
    with open(os.path.join(CONFIG, name)) as f:
        return yaml.safe_load(f)


DEFAULT, SWAP8 = load('default.yaml'), load('swap8.yaml')


def scenario(name, seed):
    """(start poses, adjacency, steps) of one run."""
    if name in ('series1', 'series3'):
        f = DEFAULT['formations']
        start = np.array(spawn_poses(len(DEFAULT['agents']), seed))
        steps = ([(f['square'], 0.0), (f['line'], 0.0)] if name == 'series1'
                 else [(f['line'], 0.0), (f['line'], math.pi / 2)])
        return start, DEFAULT['adjacency'], steps
    rng = np.random.default_rng(seed)
    f = SWAP8['formations']
    phi = rng.uniform(-math.pi, math.pi)
    c, s = math.cos(phi), math.sin(phi)
    xy = CENTER + np.array(f['circle'], float) @ np.array([[c, -s], [s, c]]).T + rng.uniform(-0.1, 0.1, (8, 2))
    start = np.column_stack((xy, rng.uniform(-math.pi, math.pi, 8)))
    return start, SWAP8['adjacency'], [(f['swap'], phi)]


def one(job):
    name, seed = job
    start, a, steps = scenario(name, seed)
    off = closed_loop.run(start, a, steps)
    filt = safety.SafetyFilter(ARENA)
    t = time.perf_counter()
    on = closed_loop.run(start, a, steps, safety=filt)
    wall = time.perf_counter() - t
    keys = ('reached', 'time', 'closest', 'wall', 'blocked', 'stopped', 'qps')
    return name, seed, {k: off[k] for k in keys}, dict({k: on[k] for k in keys}, cpu=wall)


def fmt(values, f='%.2f'):
    v = np.asarray(values, float)
    return (f + ' / ' + f) % (v.min(), np.median(v)) if len(v) else '-'


def table(results, runs, distance):
    rows = ['| | series 1 (square, then line) | series 3 (line, then rotated 90°) | 8 turtles swap across a circle |',
            '|---|---|---|---|']
    names = ('series1', 'series3', 'swap8')
    by = {n: [r for r in results if r[0] == n] for n in names}

    def row(label, fn):
        rows.append('| %s | %s |' % (label, ' | '.join(fn(by[n]) for n in names)))
    row('closest approach without the filter, min / median (m)', lambda rs: fmt([r[2]['closest'] for r in rs]))
    row('closest approach with the filter, min / median (m)', lambda rs: fmt([r[3]['closest'] for r in rs]))
    row('runs closer than %.2f m without / with' % distance, lambda rs: '%d / **%d**' % (
        sum(r[2]['closest'] < distance for r in rs), sum(r[3]['closest'] < distance for r in rs)))
    row('runs closer than 0.36 m (a TurtleBot 2) without / with', lambda rs: '%d / %d' % (
        sum(r[2]['closest'] < 0.36 for r in rs), sum(r[3]['closest'] < 0.36 for r in rs)))
    row('closest approach to a wall with the filter, min (m)', lambda rs: '%.2f' % min(r[3]['wall'] for r in rs))
    row('deadlocks (a turtle held still %g s while it wants to move) with' % 5.0,
        lambda rs: '**%d**' % sum(bool(r[3]['blocked']) for r in rs))
    row('runs with an infeasible QP (a turtle stopped) with', lambda rs: '%d' % sum(r[3]['stopped'] > 0 for r in rs))
    row('formation not reached (120 s a step) without / with', lambda rs: '%d / **%d**' % (
        sum(not r[2]['reached'] for r in rs), sum(not r[3]['reached'] for r in rs)))

    def ratio(rs):
        q = [r[3]['time'] / r[2]['time'] for r in rs if r[2]['reached'] and r[3]['reached']]
        return '**%.2f** / %.2f' % (np.median(q), max(q)) if q else '-'
    row('time to formation with / without the filter, median / worst', ratio)
    row('time to formation without, median (s simulated)', lambda rs: '%.1f' % np.median([r[2]['time'] for r in rs]))
    row('QPs solved per run with the filter, median', lambda rs: '%d' % np.median([r[3]['qps'] for r in rs]))
    counts = ', '.join('%d of %s' % (len(by[n]), n) for n in names)
    done = set(len(by[n]) for n in names)
    if done == {runs}:
        return '\n'.join(rows) + '\n\n%d runs of each, seeds 0-%d.\n' % (runs, runs - 1)
    return '\n'.join(rows) + '\n\nRuns done: %s (of %d asked for each; seeds from 0 up).\n' % (counts, runs)


def qp_cost(seed=0):
    """Median and worst ms per QP of each solver on the QPs of one swap8 run."""
    problems = []
    keep = qp.SOLVERS['cvxopt']

    def recording(p, q, g, h):
        problems.append((p, q, g, h))
        return keep(p, q, g, h)
    filt = safety.SafetyFilter(ARENA)
    filt.solve_qp = recording
    start, a, steps = scenario('swap8', seed)
    closed_loop.run(start, a, steps, safety=filt)
    out = {}
    for name, solve in sorted(qp.SOLVERS.items()):
        ts = []
        for prob in problems:
            t = time.perf_counter()
            solve(*prob)
            ts.append(1e3 * (time.perf_counter() - t))
        out[name] = (np.median(ts), max(ts), len(problems), int(np.median([len(p[3]) for p in problems])))
    return out


def picture(path, seed, distance):
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    from headless_turtlesim.kinematics import WORLD
    start, a, steps = scenario('swap8', seed)
    fig, axes = plt.subplots(1, 2, figsize=(11, 5.6))
    for ax, filt, title in ((axes[0], None, 'without the filter'), (axes[1], safety.SafetyFilter(ARENA), 'with the filter')):
        r = closed_loop.run(start, a, steps, safety=filt, record=True)
        traj = r['trajectory']
        colors = plt.cm.tab10(np.arange(traj.shape[1]) % 10)
        for k in range(traj.shape[1]):
            ax.plot(traj[:, k, 0], traj[:, k, 1], color=colors[k], lw=1.2)
            ax.plot(*traj[0, k, :2], 'o', color=colors[k], ms=5)
            ax.plot(*traj[-1, k, :2], 's', color=colors[k], ms=5)
        # where the closest approach happened: both turtles drawn at their safety radius
        d = np.array([safety.SafetyFilter.closest_approach(p)[0] for p in traj])
        t = int(np.argmin(d))
        _, i, j = safety.SafetyFilter.closest_approach(traj[t])
        for k in (i, j):
            ax.add_patch(plt.Circle(traj[t, k, :2], distance / 2, fill=False, color='k', lw=1))
        ax.set_title('%s: closest %.2f m, formation in %.1f s' % (title, d[t], r['time']))
        ax.set_xlim(CENTER - 4, CENTER + 4)
        ax.set_ylim(CENTER - 4, CENTER + 4)
        ax.set_aspect('equal')
        ax.grid(alpha=0.3)
    fig.suptitle('Eight turtles swap across a circle (seed %d, %g m safety distance; o start, '
                 '□ end, circles: the closest pair at half the safety distance, world %.1f m)'
                 % (seed, distance, WORLD), fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=80)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    ap.add_argument('--runs', type=int, default=200)
    ap.add_argument('--jobs', type=int, default=2)
    ap.add_argument('--out', default=os.path.join(HERE, 'safety.md'))
    ap.add_argument('--picture', default=os.path.join(HERE, 'safety.png'))
    ap.add_argument('--log', help='append finished runs here (JSON lines) and skip those already in it')
    ap.add_argument('--max-wall', type=float, default=math.inf, help='s after which no run is started')
    args = ap.parse_args()
    distance = safety.DEFAULTS['safety_distance']
    results = []
    if args.log and os.path.exists(args.log):
        with open(args.log) as f:
            results = [tuple(json.loads(line)) for line in f if line.strip()]
        results = [r for r in results if r[1] < args.runs]
    have = {(r[0], r[1]) for r in results}
    # seed by seed, so that a run stopped early has about as many of each scenario
    jobs = [(n, s) for s in range(args.runs) for n in ('series1', 'series3', 'swap8') if (n, s) not in have]
    t0 = time.monotonic()
    started, load0 = time.strftime('%Y-%m-%d %H:%M %Z'), os.getloadavg()[0]
    log = open(args.log, 'a') if args.log else None
    with Pool(args.jobs) as pool:
        for k, r in enumerate(pool.imap(one, jobs)):
            results.append(r)
            if log:
                log.write(json.dumps(r) + '\n')
                log.flush()
            if (k + 1) % 10 == 0:
                sys.stderr.write('%d/%d runs, %.0f s\n' % (k + 1, len(jobs), time.monotonic() - t0))
            if time.monotonic() - t0 > args.max_wall:
                sys.stderr.write('--max-wall %g s reached after %d runs\n' % (args.max_wall, k + 1))
                pool.terminate()
                break
    results.sort(key=lambda r: (r[0], r[1]))
    md = ['# Safety filter: %d random starts each, with and without it' % args.runs, '',
          'Produced on %s (%d cores, load average %.1f at the start) by `/usr/bin/python3 bench/safety.py %s` '
          '(the ROS-free model of the loop, formation_testbed.closed_loop; filter defaults of '
          'formation_safety.defaults).' % (started, os.cpu_count(), load0, ' '.join(sys.argv[1:])), '',
          table(results, args.runs, distance)]
    cost = qp_cost()
    md += ['QP cost on the %d QPs of one swap8 run (16 variables, median %d constraints), ms per QP, median / worst:'
           % (cost['cvxopt'][2], cost['cvxopt'][3]), '']
    md += ['- %s: %.2f / %.2f' % (name, c[0], c[1]) for name, c in sorted(cost.items())]
    bad = [(r[0], r[1]) for r in results if r[3]['closest'] < distance or r[3]['blocked'] or not r[3]['reached']]
    md += ['', 'Runs that missed an aim with the filter: %s' % (', '.join('%s seed %d' % b for b in bad) or 'none')]
    off = sorted((r[2]['closest'], r[1]) for r in results if r[0] == 'series1')
    md += ['', 'series 1 seeds that come closest without the filter: %s'
           % ', '.join('%d (%.3f m)' % (s, d) for d, s in off[:5])]
    md += ['', 'Wall time: %.0f s with %d processes%s.' % (time.monotonic() - t0, args.jobs,
                                                          ' (continued from %s)' % args.log if have else ''), '']
    with open(args.out, 'w') as f:
        f.write('\n'.join(md))
    picture(args.picture, 0, distance)
    print('\n'.join(md))


if __name__ == '__main__':
    main()
