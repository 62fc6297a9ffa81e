#!/usr/bin/env python3
"""Benchmark of the safety filters on the ROS-free model of the loop: central, per robot, none.

    /usr/bin/python3 bench/safety.py [--runs 200] [--runs-large 20] [--jobs 2] [--out bench/safety.md]
                                     [--picture bench/safety.png] [--log FILE] [--max-wall S]
                                     [--scenarios series1,series3,swap8,circle20,cross50,circle50]
                                     [--json FILE]

Scenarios (each from seeded random starts, run without a filter, with the central one
(formation_safety.central: one QP over every robot) and with one filter per robot
(formation_safety.decentralized: each robot its own share of every pair), side by side):
  series1  the report's four turtles, spawned as spawn_agents does (seed k), square then line
  series3  the same spawns, line then the line rotated 90 degrees counter-clockwise
  swap8    eight turtles on a circle of radius 3 m about the world's centre (random rotation,
           positions jittered by up to 0.1 m, random headings) that swap to the opposite side
           (config/swap8.yaml)
  circle20 twenty turtles on a circle of radius 4.5 m, each to the opposite side (complete
           graph); --runs-large starts
  cross50  fifty turtles at seeded random starts (spawn_agents' placement, 1 m apart), each to
           the point opposite the world's centre, all crossing it (a circle of fifty does not fit
           turtlesim's world at 0.5 m: the look-ahead points' 0.8 m need a radius of 6.4 m);
           --runs-large starts
  circle50 issue 21's fifty-turtle circle swap: fifty turtles on a circle of radius 9.2 m (slots
           1.16 m apart), each to the opposite side (complete graph), in a world twice
           turtlesim's (22.2 m: the model's walls, the filters' and the goals' arena); --runs-large
           starts
It writes a markdown table (--out), a picture of one swap8 crossing with and without the filter
(--picture), and the cost per QP of cvxopt and scipy (SLSQP) on the same problems.
--base turtlebot2|turtlebot3 runs every turtle on that base and localization model
(headless_turtlesim.bases, as the simulator's base:=...: command latency, acceleration limits,
the base's caps and timeout; late, noisy poses), the controllers and the filters with the
profile's caps (config/base/<profile>.yaml, as the launch files load them), and adds each run
without a filter on the ideal base, for the time to formation against ideal.
--log FILE appends every finished run to FILE (one JSON line each) and skips the runs already in
it, so an interrupted benchmark can be continued; --max-wall S stops starting runs after S seconds
and writes the table of the runs done (the table says how many of each).
--json FILE writes the page (without its title) and the runs that missed an aim as JSON, for
make bench (bench/run_all.py puts the tables in bench/results.md and doc/benchmarks.md).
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
from formation_safety.decentralized import RobotTeam  # noqa: E402
from formation_testbed.closed_loop import ARENA  # noqa: E402
from formation_testbed import closed_loop  # noqa: E402
from formation_testbed.placement import spawn_poses  # noqa: E402
from headless_turtlesim import bases  # noqa: E402
from headless_turtlesim.kinematics import CENTER  # noqa: E402

CONFIG = os.path.join(ROOT, 'src', 'formation_bringup', 'config')


def load(name):
    with open(os.path.join(CONFIG, name)) as f:
        return yaml.safe_load(f)


DEFAULT, SWAP8 = load('default.yaml'), load('swap8.yaml')


def complete(n):
    """The complete graph, weights 1/(n-1): weight-balanced, so the start's centroid is kept."""
    return ((np.ones((n, n)) - np.eye(n)) / (n - 1)).tolist()


SCENARIOS = ('series1', 'series3', 'swap8', 'circle20', 'cross50', 'circle50')
LARGE = ('circle20', 'cross50', 'circle50')
# m, the side of a scenario's square world, when it is not turtlesim's (closed_loop.run's world)
WORLDS = {'circle50': 2.0 * ARENA[2]}
FILTERS = ('central', 'robot')
TITLES = {'series1': 'series 1 (square, then line)', 'series3': 'series 3 (line, then rotated 90°)',
          'swap8': '8 turtles swap across a circle', 'circle20': '20 turtles swap across a circle',
          'cross50': '50 turtles cross the centre',
          'circle50': '50 turtles swap across a circle (world 22.2 m)'}


def world_of(name):
    """m, the side of the square world of scenario ``name``."""
    return WORLDS.get(name, ARENA[2])


def make_filter(kind, n, caps=None, world=ARENA[2]):
    caps = caps or {}
    arena = (0.0, 0.0, world, world)
    return safety.SafetyFilter(arena, **caps) if kind == 'central' else RobotTeam(arena, n, **caps)


def profile_caps(base):
    """The controller's and the filter's caps for a base profile (config/base/<base>.yaml)."""
    return load(os.path.join('base', '%s.yaml' % base)) or {}


def scenario(name, seed):
    """(start poses, adjacency, steps) of one run."""
    if name in ('series1', 'series3'):
        f = DEFAULT['formations']
        start = np.array(spawn_poses(len(DEFAULT['agents']), seed))
        steps = ([(f['square'], 0.0), (f['line'], 0.0)] if name == 'series1'
                 else [(f['line'], 0.0), (f['line'], math.pi / 2)])
        return start, DEFAULT['adjacency'], steps
    if name in ('circle20', 'circle50'):
        rng = np.random.default_rng(seed)
        n, radius = (20, 4.5) if name == 'circle20' else (50, 9.2)
        centre = world_of(name) / 2.0
        ang = 2 * math.pi * np.arange(n) / n + rng.uniform(-math.pi, math.pi)
        ring = np.column_stack((np.cos(ang), np.sin(ang))) * radius
        start = np.column_stack((centre + ring + rng.uniform(-0.1, 0.1, (n, 2)), rng.uniform(-math.pi, math.pi, n)))
        return start, complete(n), [((-ring).tolist(), 0.0)]
    if name == 'cross50':
        start = np.array(spawn_poses(50, seed))
        return start, complete(50), [((CENTER - start[:, :2]).tolist(), 0.0)]
    rng = np.random.default_rng(seed)
    f = SWAP8['formations']
    phi = rng.uniform(-math.pi, math.pi)
    c, s = math.cos(phi), math.sin(phi)
    xy = CENTER + np.array(f['circle'], float) @ np.array([[c, -s], [s, c]]).T + rng.uniform(-0.1, 0.1, (8, 2))
    start = np.column_stack((xy, rng.uniform(-math.pi, math.pi, 8)))
    return start, SWAP8['adjacency'], [(f['swap'], phi)]


def one(job):
    """(scenario, seed, {'off': ..., 'central': ..., 'robot': ...[, 'ideal': ...]}) of one start."""
    name, seed, filters = job[:3]
    base = job[3] if len(job) > 3 else 'ideal'
    start, a, steps = scenario(name, seed)
    keys = ('reached', 'time', 'closest', 'wall', 'blocked', 'stopped', 'qps')
    caps = profile_caps(base)
    world = world_of(name)
    model = dict(base=base, seed=seed, control=caps, world=world)
    out = {'off': {k: v for k, v in closed_loop.run(start, a, steps, **model).items() if k in keys}}
    if base != 'ideal':
        out['ideal'] = {k: v for k, v in closed_loop.run(start, a, steps, world=world).items() if k in keys}
    for kind in filters:
        t = time.perf_counter()
        r = closed_loop.run(start, a, steps, safety=make_filter(kind, len(start), caps, world), **model)
        out[kind] = dict({k: r[k] for k in keys}, cpu=time.perf_counter() - t)
    return name, seed, out


def fmt(values, f='%.2f'):
    v = np.asarray(values, float)
    return (f + ' / ' + f) % (v.min(), np.median(v)) if len(v) else '-'


def table(results, names, distance):
    """Markdown: a column per scenario, for each filter a block of rows."""
    rows = ['| | %s |' % ' | '.join(TITLES[n] for n in names), '|---|%s' % ('---|' * len(names))]
    by = {n: [r for r in results if r[0] == n] for n in names}

    def row(label, fn):
        rows.append('| %s | %s |' % (label, ' | '.join(fn(by[n]) if by[n] else '-' for n in names)))
    row('starts', lambda rs: '%d' % len(rs))
    row('without a filter: closest approach, min / median (m)', lambda rs: fmt([r[2]['off']['closest'] for r in rs]))
    row('without: runs closer than %.2f m' % distance, lambda rs: '%d' % sum(r[2]['off']['closest'] < distance for r in rs))
    row('without: time to formation, median (s simulated)', lambda rs: '%.1f' % np.median([r[2]['off']['time'] for r in rs]))
    for kind in [k for k in FILTERS if any(k in r[2] for r in results)]:   # the filters run
        def has(rs, kind=kind):
            return [r for r in rs if kind in r[2]]

        def ratio(rs, kind=kind):
            q = [r[2][kind]['time'] / r[2]['off']['time'] for r in has(rs) if r[2]['off']['reached'] and r[2][kind]['reached']]
            return '**%.2f** / %.2f' % (np.median(q), max(q)) if q else '-'
        label = {'central': '**central**', 'robot': '**per robot**'}[kind]
        row('%s: closest approach, min / median (m)' % label, lambda rs, kind=kind: fmt([r[2][kind]['closest'] for r in has(rs)]))
        row('%s: runs closer than %.2f m' % (label, distance), lambda rs, kind=kind: '**%d**' % sum(
            r[2][kind]['closest'] < distance for r in has(rs)))
        row('%s: closest approach to a wall, min (m)' % label, lambda rs, kind=kind: '%.2f' % min(
            [r[2][kind]['wall'] for r in has(rs)] or [math.nan]))
        row('%s: deadlocks (held still 5 s while it wants to move)' % label, lambda rs, kind=kind: '**%d**' % sum(
            bool(r[2][kind]['blocked']) for r in has(rs)))
        row('%s: not reached (120 s a step)' % label, lambda rs, kind=kind: '**%d** (without: %d)' % (
            sum(not r[2][kind]['reached'] for r in has(rs)), sum(not r[2]['off']['reached'] for r in has(rs))))
        row('%s: time to formation over the unfiltered, median / worst' % label, ratio)
        if any('ideal' in r[2] for r in results):
            def over_ideal(rs, kind=kind):
                q = [r[2][kind]['time'] / r[2]['ideal']['time'] for r in has(rs)
                     if 'ideal' in r[2] and r[2]['ideal']['reached'] and r[2][kind]['reached']]
                return '**%.2f** / %.2f' % (np.median(q), max(q)) if q else '-'
            row('%s: time to formation over the ideal base\'s unfiltered, median / worst' % label, over_ideal)
        row('%s: wall time of one run, median (s)' % label, lambda rs, kind=kind: '%.1f' % np.median(
            [r[2][kind]['cpu'] for r in has(rs)] or [math.nan]))
    return '\n'.join(rows) + '\n'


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


def robot_qp_cost(seed=0):
    """Median and worst us per QP of the per-robot filter's exact solver (qp.nearest_2d, on the
    rows qp.nearest_rows was given) and of cvxopt (qp.nearest, the solver it had), side by side
    on the QPs of one swap8 run of RobotTeam, and the largest distance between their answers."""
    problems = []
    keep = qp.nearest_rows

    def recording(ux, uy, rows, tol=1e-9):
        problems.append((np.array([ux, uy]), np.array([r[:2] for r in rows], float).reshape(-1, 2),
                         np.array([r[2] for r in rows], float)))
        return keep(ux, uy, rows, tol)
    qp.nearest_rows = recording
    try:
        start, a, steps = scenario('swap8', seed)
        closed_loop.run(start, a, steps, safety=RobotTeam(ARENA, len(start)))
    finally:
        qp.nearest_rows = keep
    out, answers = {}, {}
    for name, solve in (('exact (nearest_2d)', qp.nearest_2d),
                        ('cvxopt (nearest)', lambda u, g, b: qp.nearest(u, g, b))):
        ts, answers[name] = [], []
        for u, g, b in problems:
            t = time.perf_counter()
            answers[name].append(solve(u, g, b))
            ts.append(1e6 * (time.perf_counter() - t))
        out[name] = (np.median(ts), max(ts), len(problems), int(np.median([len(p[2]) for p in problems])))
    x, y = answers.values()
    differ = max((np.linalg.norm(p - q) for p, q in zip(x, y) if p is not None and q is not None), default=0.0)
    return out, differ, sum((p is None) != (q is None) for p, q in zip(x, y))


def robot_qp_lines():
    cost, differ, disagree = robot_qp_cost()
    n, rows = next(iter(cost.values()))[2:]
    lines = ['Per-robot QP cost on the %d QPs of one swap8 run with a filter per robot (2 variables, median %d '
             'constraints), us per QP, median / worst, side by side in one run:' % (n, rows), '']
    lines += ['- %s: %.0f / %.0f' % (name, c[0], c[1]) for name, c in cost.items()]
    lines += ['', 'Largest distance between the two answers: %.2g (m/s); problems where one found no solution '
              'and the other one did: %d' % (differ, disagree)]
    return '\n'.join(lines)


def picture(path, seed, distance):
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    from headless_turtlesim.kinematics import WORLD
    start, a, steps = scenario('swap8', seed)
    fig, axes = plt.subplots(1, 3, figsize=(16, 5.6))
    for ax, filt, title in ((axes[0], None, 'without a filter'), (axes[1], safety.SafetyFilter(ARENA), 'central filter'),
                            (axes[2], RobotTeam(ARENA, len(start)), 'a filter per robot')):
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


def shown_args(argv):
    """The command line as the page shows it: without --json's file (make bench's temporary one)."""
    out, skip = [], False
    for a in argv:
        if skip:
            skip = False
        elif a == '--json':
            skip = True
        elif not a.startswith('--json='):
            out.append(a)
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    ap.add_argument('--runs', type=int, default=200)
    ap.add_argument('--jobs', type=int, default=2)
    ap.add_argument('--out', default=os.path.join(HERE, 'safety.md'))
    ap.add_argument('--picture', default=os.path.join(HERE, 'safety.png'))
    ap.add_argument('--log', help='append finished runs here (JSON lines) and skip those already in it')
    ap.add_argument('--max-wall', type=float, default=math.inf, help='s after which no run is started')
    ap.add_argument('--runs-large', type=int, default=20, help='starts of circle20, cross50 and circle50')
    ap.add_argument('--scenarios', default=','.join(SCENARIOS))
    ap.add_argument('--filters', default=','.join(FILTERS))
    ap.add_argument('--qp-only', action='store_true', help="print the per-robot QP's cost, exact against cvxopt, and exit")
    ap.add_argument('--base', default='ideal', choices=('ideal', 'turtlebot2', 'turtlebot3'),
                    help='the base and localization model of every turtle (headless_turtlesim.bases)')
    ap.add_argument('--no-extras', action='store_true', help='the table only: no QP costs, no picture')
    ap.add_argument('--json', help='also write the page (without its title) and the misses here, for make bench')
    args = ap.parse_args()
    if args.qp_only:
        print(robot_qp_lines())
        return
    names = [n for n in args.scenarios.split(',') if n]
    filters = tuple(f for f in args.filters.split(',') if f)
    distance = safety.DEFAULTS['safety_distance']
    results = []
    if args.log and os.path.exists(args.log):
        with open(args.log) as f:
            results = [tuple(json.loads(line)) for line in f if line.strip()]
        results = [r for r in results if isinstance(r[2], dict) and 'off' in r[2] and r[0] in names
                   and r[1] < (args.runs_large if r[0] in LARGE else args.runs)
                   and (len(r) > 3 and r[3] == args.base or len(r) == 3 and args.base == 'ideal')]
    have = {(r[0], r[1]) for r in results}
    # seed by seed, so that a run stopped early has about as many of each scenario
    jobs = [(n, s, filters, args.base) for s in range(max(args.runs, args.runs_large)) for n in names
            if s < (args.runs_large if n in LARGE else args.runs) and (n, s) not in have]
    t0 = time.monotonic()
    started, load0 = time.strftime('%Y-%m-%d %H:%M %Z'), os.getloadavg()[0]
    log = open(args.log, 'a') if args.log else None
    with Pool(args.jobs) as pool:
        for k, r in enumerate(pool.imap(one, jobs)):
            results.append(r)
            if log:
                log.write(json.dumps(list(r) + [args.base]) + '\n')
                log.flush()
            if (k + 1) % 10 == 0:
                sys.stderr.write('%d/%d runs, %.0f s\n' % (k + 1, len(jobs), time.monotonic() - t0))
            if time.monotonic() - t0 > args.max_wall:
                sys.stderr.write('--max-wall %g s reached after %d runs\n' % (args.max_wall, k + 1))
                pool.terminate()
                break
    results.sort(key=lambda r: (r[0], r[1]))
    results = [r[:3] for r in results]
    on = '' if args.base == 'ideal' else ' on %s bases' % args.base
    kinds = ' and '.join({'central': 'central', 'robot': 'per robot'}[k] for k in FILTERS if k in filters)
    md = ['# Safety filters: %s, from the same random starts, and none%s' % (kinds, on), '',
          'Produced on %s (%d cores, load average %.1f at the start) by `/usr/bin/python3 bench/safety.py %s` '
          '(the ROS-free model of the loop, formation_testbed.closed_loop; filter defaults of '
          'formation_safety.defaults; each row from the runs done, the starts row says how many).'
          % (started, os.cpu_count(), load0, ' '.join(shown_args(sys.argv[1:]))), '']
    if args.base != 'ideal':
        md += ['Every turtle on the `%s` model (headless_turtlesim.bases: %s); controllers and filters with '
               'the profile\'s caps %s.' % (args.base, ', '.join('%s %g' % kv for kv in sorted(
                   bases.resolve(args.base).items()) if kv[0] != 'holonomic'), profile_caps(args.base)), '']
    md += [table(results, names, distance)]
    if not args.no_extras:
        cost = qp_cost()
        md += ['QP cost on the %d QPs of one swap8 run (16 variables, median %d constraints), ms per QP, median / worst:'
               % (cost['cvxopt'][2], cost['cvxopt'][3]), '']
        md += ['- %s: %.2f / %.2f' % (name, c[0], c[1]) for name, c in sorted(cost.items())]
        md += ['', robot_qp_lines()]
    bad = ['%s seed %d (%s)' % (r[0], r[1], kind) for r in results for kind in filters if kind in r[2]
           and (r[2][kind]['closest'] < distance or r[2][kind]['blocked'] or not r[2][kind]['reached'])]
    md += ['', 'Runs that missed an aim with a filter: %s' % (', '.join(bad) or 'none')]
    off = sorted((r[2]['off']['closest'], r[1]) for r in results if r[0] == 'series1')
    md += ['', 'series 1 seeds that come closest without the filter: %s'
           % ', '.join('%d (%.3f m)' % (s, d) for d, s in off[:5])]
    md += ['', 'Wall time: %.0f s with %d processes%s.' % (time.monotonic() - t0, args.jobs,
                                                          ' (continued from %s)' % args.log if have else ''), '']
    with open(args.out, 'w') as f:
        f.write('\n'.join(md))
    if args.json:
        starts = {n: sum(1 for r in results if r[0] == n) for n in names}
        with open(args.json, 'w') as f:
            json.dump({'title': md[0].lstrip('# '), 'markdown': '\n'.join(md[2:]), 'missed': bad, 'starts': starts,
                       'base': args.base, 'filters': list(filters), 'out': os.path.relpath(args.out, ROOT)}, f, indent=1)
    if not args.no_extras:
        picture(args.picture, 0, distance)
    print('\n'.join(md))


if __name__ == '__main__':
    main()
