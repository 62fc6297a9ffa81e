#!/usr/bin/env python3
"""Benchmark: the per-robot safety filter's cost per command, this tree against another commit.

    /usr/bin/python3 bench/robot_filter.py [--against REV] [--repeats 3] [--out bench/robot_filter.md]

Records every call of formation_safety.decentralized.RobotFilter.filter (each robot's pose, its
wanted command, every other robot's pose and age, the time) in runs of the ROS-free model of the
loop (formation_testbed.closed_loop, as bench/safety.py runs them): series 1 (seed 3), the
8-turtle swap (seed 1), the 20-turtle circle swap (seed 0, 40 s) and the 50 turtles crossing the
centre (seed 0, 25 s; dense: most robots have several neighbours in range). Then replays those
calls, in their order, on fresh filters of this tree's formation_safety and of REV's (``git
archive``, default HEAD: the committed code against the working tree's), each in a process of
its own, alternately ``--repeats`` times, and reports the median microseconds per call of each,
their ratio, the largest difference between the two versions' commands and the calls whose
flags (acted, stopped, solved, escaping, neighbours) differ. The rest of the workspace
(formation_common, the model) is this tree's for both.
"""
import argparse
import os
import pickle
import subprocess
import sys
import tarfile
import tempfile
import io

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
PKG = 'src/formation_safety/src'
RUNS = (('series1', 3, 60.0), ('swap8', 1, 60.0), ('circle20', 0, 40.0), ('cross50', 0, 25.0))


def record(path):
    """Runs the model with the per-robot filter and pickles every filter call to ``path``."""
    sys.path.insert(0, HERE)
    import safety as bench_safety
    from formation_safety import decentralized
    from formation_testbed import closed_loop
    calls, keep = [], decentralized.RobotFilter.filter

    def recording(self, pose, wanted, neighbours=(), now=None, pose_age=0.0):
        calls.append((id(self), np.array(pose, float), np.array(wanted, float),
                      np.array(neighbours, float).reshape(-1, 4), now, pose_age))
        return keep(self, pose, wanted, neighbours, now, pose_age)
    decentralized.RobotFilter.filter = recording
    out = []
    try:
        for name, seed, limit in RUNS:
            calls.clear()
            start, a, steps = bench_safety.scenario(name, seed)
            team = bench_safety.make_filter('robot', len(start))
            closed_loop.run(start, a, steps, safety=team, step_timeout=limit)
            index = {id(r): k for k, r in enumerate(team.robots)}
            out.append((name, len(start), [(index[c[0]],) + c[1:] for c in calls]))
    finally:
        decentralized.RobotFilter.filter = keep
    with open(path, 'wb') as f:
        pickle.dump(out, f)


def replay(calls_path, result_path):
    """Replays the recorded calls on fresh filters of whichever formation_safety is on the path:
    {scenario: (us per call, [(cmd, flags)])}."""
    import time
    from formation_safety.decentralized import RobotFilter
    from formation_testbed.closed_loop import ARENA
    with open(calls_path, 'rb') as f:
        data = pickle.load(f)
    out = {}
    for name, n, calls in data:
        robots = [RobotFilter(ARENA) for _ in range(n)]
        t = time.perf_counter()
        res = [robots[k].filter(pose, wanted, nb, now, age) for k, pose, wanted, nb, now, age in calls]
        dt = time.perf_counter() - t
        out[name] = (1e6 * dt / len(calls), [(r.cmd.tolist(), (bool(r.acted), bool(r.stopped), bool(r.solved),
                                                                bool(r.escaping), int(r.neighbours))) for r in res])
    with open(result_path, 'wb') as f:
        pickle.dump(out, f)


def run_replay(pkg_dir, calls_path, tmp, tag):
    result = os.path.join(tmp, 'result_%s.pkl' % tag)
    env = dict(os.environ)
    env['PYTHONPATH'] = pkg_dir + os.pathsep + env.get('PYTHONPATH', '')
    subprocess.run([sys.executable, __file__, '--replay', calls_path, result], env=env, check=True)
    with open(result, 'rb') as f:
        return pickle.load(f)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--against', default='HEAD', help='the commit to compare with (default HEAD)')
    ap.add_argument('--repeats', type=int, default=3)
    ap.add_argument('--out', help='write the table to this file too')
    ap.add_argument('--replay', nargs=2, help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.replay:
        return replay(*args.replay)
    rev = subprocess.run(['git', '-C', ROOT, 'rev-parse', '--short', args.against], check=True,
                         capture_output=True, text=True).stdout.strip()
    dirty = subprocess.run(['git', '-C', ROOT, 'status', '--porcelain', '--', PKG], capture_output=True,
                           text=True).stdout.strip()
    with tempfile.TemporaryDirectory(prefix='robot_filter_') as tmp:
        archive = subprocess.run(['git', '-C', ROOT, 'archive', rev, PKG], check=True, capture_output=True).stdout
        with tarfile.open(fileobj=io.BytesIO(archive)) as tar:
            tar.extractall(os.path.join(tmp, 'against'))
        versions = {'this tree': os.path.join(ROOT, PKG), rev: os.path.join(tmp, 'against', PKG)}
        calls = os.path.join(tmp, 'calls.pkl')
        record(calls)
        times, answers = {v: {} for v in versions}, {}
        for k in range(args.repeats):
            for v, d in versions.items():
                res = run_replay(d, calls, tmp, '%d_%s' % (k, v.replace(' ', '_')))
                for name, (us, ans) in res.items():
                    times[v].setdefault(name, []).append(us)
                    answers[v, name] = ans
    this, other = versions
    lines = ['Per-robot filter, us per call (median of %d alternate replays), this tree%s against %s, '
             'on the calls of the model runs (`/usr/bin/python3 bench/robot_filter.py --against %s`):'
             % (args.repeats, ' (uncommitted changes)' if dirty else '', rev, args.against), '',
             '| run | calls | %s | %s | ratio | largest command difference | calls whose flags differ |' % (rev, this),
             '|---|---:|---:|---:|---:|---:|---:|']
    for name, _, _ in RUNS:
        a, b = answers[other, name], answers[this, name]
        worst = max(float(np.abs(np.subtract(x[0], y[0])).max()) for x, y in zip(a, b))
        flags = sum(x[1] != y[1] for x, y in zip(a, b))
        ta, tb = np.median(times[other][name]), np.median(times[this][name])
        lines.append('| %s | %d | %.0f | %.0f | %.2f | %.2g | %d |' % (name, len(a), ta, tb, tb / ta, worst, flags))
    text = '\n'.join(lines) + '\n'
    print(text)
    if args.out:
        with open(args.out, 'w') as f:
            f.write(text)


if __name__ == '__main__':
    sys.exit(main())
