#!/usr/bin/env python3
"""`make bench`: runs the benchmarks of its plan and writes bench/results.md and bench/results.json.

Run after `make build` and sourcing devel/setup.bash:
    /usr/bin/python3 bench/run_all.py [--seeds 6] [--budget 20] [--out bench]
Each benchmark runs as its own process, one after the other (they would disturb each other's
timings side by side), with --json to a temporary file; this script gathers those figures,
with the date, the machine's core count and load, the versions and the commit, into
results.json, and the same figures as Markdown tables into results.md (tools/bench_doc.py then
writes doc/benchmarks.md and the README's figures from results.json).
Nothing here passes or fails: a benchmark that exits non-zero is recorded as such, and the
rest still run. The time-to-formation runs stop starting new seeds when the budget (20 minutes)
would be exceeded, and the tables say how many seeds ran; the safety benchmarks (bench/safety.py,
the model's 200 starts a scenario, about half an hour more) run whole after them. Every bench/*.py must be in the plan
or in BY_HAND (run by hand), so that none is silently left out.
"""
import argparse
import datetime
import json
import os
import platform
import socket
import subprocess
import sys
import tempfile
import time

import numpy
import scipy

HERE = os.path.dirname(os.path.abspath(__file__))


# Run by hand only (doc/measurements.md gives each one's command and date; tools/bench_doc.py
# links their figures): one_process.py (about 17 minutes; the closed-loop steps below compare one
# process with separate ones),
# distributed.py (live central and distributed runs seed by seed).
# spacing.py (a team to formations spaced 0.94-1.25 m apart: the spacing check's evidence).
# robot_filter.py (the per-robot filter's cost per command against another commit's, on the
# same recorded calls: a before/after of a change, not a figure of one tree).
# determinism.py (square.launch at 1x and at 0, seed by seed, both modes: about 25 minutes for
# its 20 seeds, past the budget).
BY_HAND = {'one_process.py', 'distributed.py', 'close_starts.py', 'hosts.py',   # hosts.py: root, namespaces
           'spacing.py', 'robot_filter.py', 'determinism.py'}


def budgeted(step):
    """True for a step of the plan that runs until its share of the budget is spent: the
    time-to-formation series and the closed loop by team size. The paced steps are bounded by
    their own --runs (a few runs of four turtles) and run whole: held to a share of the budget,
    the 2026-12-18 plan gave the time-to-formation series 2 and 6 s, one seed each."""
    key, script, args = step
    return script == 'time_to_formation.py' or (script == 'closed_loop.py' and '--runs' not in args
                                                 and '--rtf' not in args and key != 'paced_50_one_process')


def unplanned(steps):
    """The benchmark scripts in bench/ that neither ``steps`` nor BY_HAND name."""
    planned = {s for _, s, _ in steps} | {os.path.basename(__file__)} | BY_HAND
    return sorted(f for f in os.listdir(HERE) if f.endswith('.py') and f not in planned)


# the per-robot filter on a base profile: the three scenarios of issue 24's table
SAFETY_ON_BASE = ['--runs', '200', '--scenarios', 'series1,series3,swap8', '--filters', 'robot', '--no-extras',
                  '--jobs', '2']


def plan(seeds):
    """(key, script, args): what `make bench` runs, in this order; the 20-minute budget on 2
    cores (the time-to-formation series and the scale steps are held to it, see budgeted)."""
    s = str(seeds)
    return [
        ('algorithm_step', 'algorithm_step.py', []),
        ('convergence', 'convergence.py', ['--starts', '100']),
        ('sim_rtf', 'sim_rtf.py', ['--seconds', '4']),
        ('sim_rtf_subscribed', 'sim_rtf.py', ['--seconds', '4', '--subscribed']),
        ('ttf_1x', 'time_to_formation.py', ['--seeds', s, '--rtf', '1']),
        ('ttf_0x', 'time_to_formation.py', ['--seeds', s, '--rtf', '0']),
        # the report's system (no safety filter: bench/safety.py measures that), by team size,
        # robot side as separate processes and as one; each takes half of what is left
        # the paced loop as a user starts it (default safety, per robot), at rtf 0 and at asked
        # factors, with /clock every step (publish_period:=0) beside the default once per period
        ('paced_default', 'closed_loop.py', ['--counts', '4', '--runs', '3']),
        ('paced_every_step', 'closed_loop.py', ['--counts', '4', '--runs', '3', 'publish_period:=0']),
        ('paced_one_process', 'closed_loop.py', ['--counts', '4', '--runs', '3', '--one-process']),
        ('paced_one_process_every_step', 'closed_loop.py', ['--counts', '4', '--runs', '3', '--one-process',
                                                            'publish_period:=0']),
        ('paced_asked_5', 'closed_loop.py', ['--counts', '4', '--rtf', '5']),
        ('paced_asked_10', 'closed_loop.py', ['--counts', '4', '--rtf', '10']),
        ('paced_asked_20', 'closed_loop.py', ['--counts', '4', '--rtf', '20']),
        # make demo's launch: one_process:=true (the pipelined lockstep) asked 10x and 20x
        ('paced_asked_10_one_process', 'closed_loop.py', ['--counts', '4', '--rtf', '10', '--one-process']),
        ('paced_asked_20_one_process', 'closed_loop.py', ['--counts', '4', '--rtf', '20', '--one-process']),
        # 50 turtles on the 3 m circle are 0.38 m apart: below the filter's 0.5 m, so without it
        ('paced_50_one_process', 'closed_loop.py', ['--counts', '50', '--one-process', 'safety:=false']),
        ('closed_loop_one_process', 'closed_loop.py', ['--counts', '4,10,20,50,100', '--one-process',
                                                       'safety:=false']),
        ('closed_loop', 'closed_loop.py', ['--counts', '4,10,20,50,100', 'safety:=false']),
        # the safety filters on the ROS-free model of the loop, 200 seeded starts a scenario (20 of
        # the 20- and 50-turtle ones), outside the budget (about half an hour on 2 cores, both
        # busy): central against per robot on ideal bases, then the per-robot filter on each base
        # profile; each also writes its own page (bench/safety*.md)
        ('safety', 'safety.py', ['--runs', '200', '--runs-large', '20', '--jobs', '2']),
        ('safety_turtlebot2', 'safety.py', SAFETY_ON_BASE + ['--base', 'turtlebot2', '--out',
                                                            os.path.join(HERE, 'safety_turtlebot2.md')]),
        ('safety_turtlebot3', 'safety.py', SAFETY_ON_BASE + ['--base', 'turtlebot3', '--out',
                                                            os.path.join(HERE, 'safety_turtlebot3.md')]),
    ]
SAFETY_STEPS = ('safety', 'safety_turtlebot2', 'safety_turtlebot3')
# By hand (not in make bench, for its 15 minutes): time_to_formation.py --rtf 5 lossy:=true,
# --rtf 20, --seeds 20.


def run(key, script, args, log):
    fd, path = tempfile.mkstemp(prefix='bench_%s_' % key, suffix='.json')
    os.close(fd)
    cmd = [sys.executable, os.path.join(HERE, script)] + args + ['--json', path]
    print('== %s (%s)' % (key, ' '.join([script] + args)), flush=True)
    t0 = time.monotonic()
    proc = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=log, text=True)
    wall = time.monotonic() - t0
    print(proc.stdout, flush=True)
    print('   %.0f s, exit %d' % (wall, proc.returncode), flush=True)
    try:
        with open(path) as f:
            figures = json.load(f)
    except (OSError, ValueError):
        figures = None
    finally:
        os.unlink(path)
    return {'script': script, 'args': args, 'wall_s': wall, 'exit': proc.returncode, 'figures': figures}


def git_commit():
    try:
        out = subprocess.run(['git', '-C', HERE, 'describe', '--always', '--dirty'], capture_output=True,
                             text=True, timeout=10)
        return out.stdout.strip() or None
    except (OSError, subprocess.SubprocessError):
        return None


def _fig(results, key):
    r = results.get(key)
    return r['figures'] if r and r['figures'] else None


def _missing(results, keys, what):
    ran = [k for k in keys if k in results]
    return '(%s: %s)' % (what, 'failed, see bench/results.log' if ran else 'not run')


def simulator_table(results):
    plain, sub = _fig(results, 'sim_rtf'), _fig(results, 'sim_rtf_subscribed')
    if not plain:
        return _missing(results, ['sim_rtf'], 'simulator benchmark')
    subs = {r['turtles']: r['driven_rtf'] for r in sub['rows']} if sub else {}
    def x(v):
        return 'n/a' if v is None else ('%.0f×' % v if v >= 10 else '%.1f×' % v)
    lines = ['| turtles | idle | driven | driven, every pose subscribed |', '|---:|---:|---:|---:|']
    for r in plain['rows']:
        lines.append('| %d | %s | %s | %s |' % (r['turtles'], x(r['idle_rtf']), x(r['driven_rtf']),
                                                x(subs.get(r['turtles']))))
    return '\n'.join(lines)


def ttf_table(results):
    cols = [('ttf_1x', 'at 1× real time'), ('ttf_0x', 'at `real_time_factor:=0` (as fast as it can, paced)'),
            ('ttf_5x', 'at 5× real time'), ('ttf_5x_lossy', 'at 5×, `lossy:=true`'), ('ttf_20x', 'at 20× real time')]
    figs = [(title, _fig(results, key)) for key, title in cols]
    figs = [(t, f) for t, f in figs if f]
    if not figs:
        return _missing(results, [k for k, _ in cols], 'time-to-formation benchmark')
    lines = ['| square.launch, seeds 0, 1, 2, … one after the other | %s |' % ' | '.join(t for t, _ in figs),
             '|---|' + '---|' * len(figs)]

    def cell(f, key, fmt):
        s = f['summary']
        return (fmt % (s[key + '_median'], s[key + '_worst'])) if s else 'none reached'
    lines.append('| time to formation, median (worst), s simulated | %s |'
                 % ' | '.join(cell(f, 'time', '%.1f (%.1f)') for _, f in figs))
    lines.append('| lower bound, median (worst), s | %s |' % ' | '.join(cell(f, 'bound', '%.1f (%.1f)') for _, f in figs))
    lines.append('| ratio to the bound, median (worst) | %s |'
                 % ' | '.join(cell(f, 'ratio', '**%.2f** (%.2f)') for _, f in figs))
    lines.append('| not reached | %s |' % ' | '.join('%d of %d' % (f['not_reached'], f['seeds']) for _, f in figs))
    return '\n'.join(lines)


def algorithm_tables(results):
    f = _fig(results, 'algorithm_step')
    if not f:
        return _missing(results, ['algorithm_step'], 'algorithm benchmark')
    return f['markdown'] + ('\n\n' + f['crossover_markdown'] if f.get('crossover_markdown') else '')


PACED = [('paced_default', 'default launch (separate nodes)', 0), ('paced_every_step', '… with `publish_period:=0`', 0),
         ('paced_one_process', '`one_process:=true`', 0),
         ('paced_one_process_every_step', '… with `publish_period:=0`', 0),
         ('paced_asked_5', 'default launch', 5), ('paced_asked_10', 'default launch', 10),
         ('paced_asked_20', 'default launch', 20),
         ('paced_asked_10_one_process', '`one_process:=true` (`make demo`)', 10),
         ('paced_asked_20_one_process', '`one_process:=true` (`make demo`)', 20), ('paced_50_one_process', '`one_process:=true safety:=false`', 0)]


def paced_table(results):
    """The paced loop as a user starts it: measured factor against the asked one and against the
    design's ceiling (every core busy on the CPU a step needs)."""
    lines = ['| launch | turtles | asked | real-time factor (median of runs) | runs | ceiling (every core busy) | '
             'share of the ceiling | time to formation (s simulated) | stale warnings after the start |',
             '|---|---:|---:|---:|---|---:|---:|---:|---:|']
    def x(v):
        return 'n/a' if v is None else ('%.0f×' % v if v >= 10 else '%.1f×' % v)
    for key, what, asked in PACED:
        f = _fig(results, key)
        if not f or not f.get('rows'):
            lines.append('| %s | | %s | %s | | | | | |' % (what, asked or 'as fast as it can', _missing(results, [key], key)))
            continue
        r = f['rows'][0]
        runs = [q for q in f['runs'].get(str(r['turtles']), []) if q and 'error' not in q]
        lines.append('| %s | %d | %s | **%s** | %s | %s | %s | %.1f | %d |' % (
            what, r['turtles'], '%g×' % asked if asked else 'as fast as it can (0)', x(r.get('rtf')),
            ', '.join(x(q['rtf']) for q in runs), x(r.get('ceiling')),
            '%.0f %%' % (100 * r['rtf'] / r['ceiling']) if r.get('ceiling') else 'n/a',
            r.get('reached_in') if r.get('reached_in') is not None else float('nan'),
            r.get('stale_warnings_after_start', 0)))
    return '\n'.join(lines)


def closed_loop_tables(results):
    out = []
    for key in ('closed_loop_one_process', 'closed_loop'):
        f = _fig(results, key)
        if not f:
            out.append(_missing(results, [key], key.replace('_', ' ')))
            continue
        out.append(f['markdown'])
        if f.get('profile_markdown'):
            out += ['', 'CPU per simulated step by node (ms; every process of a kind summed), while the '
                    'formation forms:', '', f['profile_markdown']]
        out.append('')
    return '\n'.join(out)


def safety_tables(results):
    """The safety benchmark's pages (bench/safety.py), each under its own heading."""
    out = []
    for key in SAFETY_STEPS:
        f = _fig(results, key)
        if not f:
            out += [_missing(results, [key], key.replace('_', ' ')), '']
            continue
        out += ['### %s (`bench/%s`)' % (f['title'][0].upper() + f['title'][1:], os.path.basename(f['out'])), '',
                f['markdown'], '']
    return '\n'.join(out)


def markdown(meta, results):
    out = ['# Benchmarks', '',
           'Written by `make bench` (`bench/run_all.py`) on %s: %s, %d cores, load average %.2f before '
           'and %.2f after, Python %s, numpy %s, scipy %s, commit %s; %.1f minutes in all. Medians of '
           'several runs; ratios measured side by side in one run. Not pass/fail tests.'
           % (meta['date'], meta['host'], meta['cores'], meta['load_before'], meta['load_after'], meta['python'],
              meta['numpy'], meta['scipy'], meta['commit'], meta['total_s'] / 60), '',
           '## One step of equation (1), and b (`bench/algorithm_step.py`)', '',
           'The report\'s loop is its section 4.2 code (per-agent `np.dot` and `np.append`, `np.kron` for '
           'b), copied into the benchmark; dense and sparse are `formation_stabilization.algorithm` with '
           'a numpy array and with a CSR adjacency. Complete graph: a_ij = 1/(n−1); ring: each agent '
           'senses its 4 nearest, a_ij = 1/4.', '', algorithm_tables(results), '',
           '## Simulator speed (`bench/sim_rtf.py`, `~real_time_factor` 0, times real time)', '',
           simulator_table(results), '',
           '## Time to formation (`bench/time_to_formation.py`, square.launch)', '', ttf_table(results), '',
           '## The paced loop as a user starts it (`bench/closed_loop.py`, square.launch, default `safety:=robot`)', '',
           'Four turtles (the report\'s square) unless said; seed 0. The ceiling is the design\'s floor as a '
           'speed: the cores times 16 ms over the CPU one simulated step takes in every process of the '
           'launch. [doc/pacing.md](../doc/pacing.md) says where the time goes.', '',
           paced_table(results), '',
           '## The closed loop by team size (`bench/closed_loop.py`, square.launch, `real_time_factor:=0`, '
           '`safety:=false`)', '',
           'Complete graph, a circle of radius 3 m, seed 0, one run per size; CPU and memory of every process '
           'of the launch; latency from a simulator pose to the cmd_vel it causes, on two sampled turtles. '
           'The robot side as one process (`one_process:=true`), then as two processes per turtle.', '',
           closed_loop_tables(results), '',
           '## Iterations of (1) to a shape error below 1e-6 (`bench/convergence.py`, 100 random starts)', '',
           (_fig(results, 'convergence') or {}).get('markdown') or _missing(results, ['convergence'], 'convergence'), '',
           '## Safety filters from random starts (`bench/safety.py`, the ROS-free model of the loop)', '',
           safety_tables(results), '',
           '## Runs', '', '| benchmark | arguments | wall time (s) | exit |', '|---|---|---:|---:|']
    for key, r in results.items():
        out.append('| %s | `%s` | %.0f | %d |' % (key, ' '.join([r['script']] + r['args']), r['wall_s'], r['exit']))
    return '\n'.join(out) + '\n'


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--seeds', type=int, default=6, help='seeds per time-to-formation configuration')
    ap.add_argument('--out', default=HERE, help='where results.md, results.json and results.log go')
    ap.add_argument('--only', help='comma-separated keys of PLAN to run (for trying one)')
    ap.add_argument('--budget', type=float, default=20.0,
                    help='minutes for the whole run: time-to-formation stops starting seeds to keep it')
    args = ap.parse_args()
    steps = plan(args.seeds)
    missing = unplanned(steps)
    if missing:
        sys.exit('bench/run_all.py: %s not in PLAN: add them' % ', '.join(missing))
    if args.only:
        keep = set(args.only.split(','))
        steps = [s for s in steps if s[0] in keep]
    os.makedirs(args.out, exist_ok=True)
    meta = {'date': datetime.datetime.now().astimezone().isoformat(timespec='seconds'),
            'host': socket.gethostname(), 'cores': os.cpu_count(), 'load_before': os.getloadavg()[0],
            'platform': platform.platform(), 'python': platform.python_version(), 'numpy': numpy.__version__,
            'scipy': scipy.__version__, 'commit': git_commit()}
    t0 = time.monotonic()
    results = {}
    with open(os.path.join(args.out, 'results.log'), 'w') as log:
        for k, (key, script, sargs) in enumerate(steps):
            if budgeted((key, script, sargs)):
                # The open-ended runs take what is left of the budget, shared out evenly, less a
                # minute for the seed in flight when a share runs out (about 45 s on a loaded machine).
                # (the scale steps, last, take what is left; a time-to-formation series at most 200 s)
                left = sum(1 for s in steps[k:] if budgeted(s))
                share = (args.budget * 60 - (time.monotonic() - t0) - 60 * left) / left
                if script == 'time_to_formation.py':
                    share = min(share, 200.0)
                sargs = sargs + ['--max-wall', '%.0f' % max(share, 0)]
            results[key] = run(key, script, sargs, log)
    meta['total_s'] = time.monotonic() - t0
    meta['load_after'] = os.getloadavg()[0]
    with open(os.path.join(args.out, 'results.json'), 'w') as f:
        json.dump({'meta': meta, 'results': results}, f, indent=1)
    with open(os.path.join(args.out, 'results.md'), 'w') as f:
        f.write(markdown(meta, results))
    print('wrote %s and %s in %.1f minutes' % (os.path.join(args.out, 'results.md'),
                                              os.path.join(args.out, 'results.json'), meta['total_s'] / 60))
    return 0


if __name__ == '__main__':
    sys.exit(main())
