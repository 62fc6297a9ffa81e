#!/usr/bin/env python3
"""Benchmark: does the asked speed change the result? square.launch at two real-time factors,
seed by seed, the trajectories compared.

Run after `make build` and sourcing devel/setup.bash:
    /usr/bin/python3 bench/determinism.py [--seeds 20] [--rtf 1,0] [--modes separate,one_process]
        [--json FILE] [--out FILE] [roslaunch args...]
For each mode (separate: the default launch, every robot's nodes its own processes;
one_process: `one_process:=true`) and each seed, it runs `square.launch seed:=SEED` at each of
the two factors (default 1x real time and 0, as fast as it can, paced), one after the other, and
records from /team_poses (the simulator's every pose of a control period, stamped with its
simulated time) each turtle's track from the formation node's first update (its ~status
started) to the formation reached. It says, per mode:
  time        the formation node's reached_in at each factor: median and worst over the seeds,
              and the largest difference of one seed's two times (the issue's aim: within 10 %);
  same        seeds whose two times are equal to the step (16 ms);
  deviation   the largest distance between one turtle's positions at the same simulated time
              since the first update in the two runs of a seed (linear interpolation between the
              poses of a control period: the two runs' first updates need not fall on the same
              phase of it), median and worst over the seeds, m; 0 means the same trajectories.
Each run is a process of its own (rospy cannot re-init a node). Prints a Markdown table.
"""
import argparse
import json
import os
import statistics
import subprocess
import sys
import time

import numpy as np

from formation_common.processes import start_roslaunch, stop_roslaunch, wait_for_launch

MODES = {'separate': [], 'one_process': ['one_process:=true']}
STEP = 0.016        # s, the simulator's step


def one_run(seed, rtf, extra, wall_limit):
    """{'reached_in', 'track': [[t, x0, y0, x1, y1, ...], ...]} of one launch, t from the first
    update; None when it was not reached within ``wall_limit``."""
    import rospy
    from formation_msgs.msg import TeamPoses
    proc = start_roslaunch(['formation_stabilization', 'square.launch', 'seed:=%d' % seed,
                            'real_time_factor:=%g' % rtf] + extra, quiet=True)
    try:
        deadline = time.monotonic() + wall_limit
        if not wait_for_launch(proc):
            return None
        rospy.init_node('bench_determinism', anonymous=True, disable_signals=True)
        from formation_common.status import StatusWatcher
        samples = []
        sub = rospy.Subscriber('/team_poses', TeamPoses, samples.append, queue_size=None)
        watcher = StatusWatcher('/formation_stabilization/status')
        st = watcher.wait(lambda s: s.reached, wall_timeout=max(0.0, deadline - time.monotonic()))
        sub.unregister()
        watcher.close()
        if st is None:
            return None
        agents, t0 = list(st.agents), st.started.to_sec()
        t1 = st.reached_at.to_sec() + 1.0
        track = []
        for m in samples:
            t = m.header.stamp.to_sec()
            if not t0 - 0.1 <= t <= t1:
                continue
            where = dict(zip(m.names, m.poses))
            if all(a in where for a in agents):
                track.append([round(t - t0, 6)] + [v for a in agents for v in (where[a].x, where[a].y)])
        return {'reached_in': st.reached_in, 'track': track}
    finally:
        stop_roslaunch(proc)
        import rospy
        rospy.signal_shutdown('run done')


def deviation(a, b):
    """The largest distance between one turtle's positions at the same time in tracks ``a`` and
    ``b`` (lists of [t, x0, y0, ...]), over the times both cover (every 0.05 s, interpolated)."""
    a, b = np.array(a, float), np.array(b, float)
    lo, hi = max(a[0, 0], b[0, 0], 0.0), min(a[-1, 0], b[-1, 0])
    if hi <= lo:
        return float('nan')
    ts = np.arange(lo, hi, 0.05)
    pa = np.stack([np.interp(ts, a[:, 0], a[:, k]) for k in range(1, a.shape[1])], axis=1)
    pb = np.stack([np.interp(ts, b[:, 0], b[:, k]) for k in range(1, b.shape[1])], axis=1)
    d = (pa - pb).reshape(len(ts), -1, 2)
    return float(np.max(np.hypot(d[..., 0], d[..., 1])))


def summarize(runs, rtfs):
    """The figures of one mode from runs {seed: {rtf: result or None}}."""
    ok = {s: r for s, r in runs.items() if all(r.get(f) for f in rtfs)}
    out = {'seeds': len(runs), 'not_reached': len(runs) - len(ok)}
    if not ok:
        return out
    for f in rtfs:
        times = [r[f]['reached_in'] for r in ok.values()]
        out['time_%g' % f] = {'median': statistics.median(times), 'worst': max(times)}
    diffs = [abs(r[rtfs[0]]['reached_in'] - r[rtfs[1]]['reached_in']) for r in ok.values()]
    rel = [abs(r[rtfs[0]]['reached_in'] - r[rtfs[1]]['reached_in']) / r[rtfs[0]]['reached_in'] for r in ok.values()]
    devs = [deviation(r[rtfs[0]]['track'], r[rtfs[1]]['track']) for r in ok.values()]
    out.update(diff_median=statistics.median(diffs), diff_worst=max(diffs), rel_median=statistics.median(rel),
               rel_worst=max(rel), same=sum(1 for d in diffs if d < STEP / 2),
               deviation_median=statistics.median(devs), deviation_worst=max(devs),
               per_seed={s: [r[f]['reached_in'] for f in rtfs] + [round(d, 4)] for (s, r), d in zip(ok.items(), devs)})
    return out


def table(results, rtfs, seeds):
    names = {'separate': 'default launch (separate processes)', 'one_process': '`one_process:=true`'}
    modes = list(results)
    lines = ['| square.launch, seeds 0..%d, at %g× and at %g× (0: as fast as it can, paced) | %s |'
             % (seeds - 1, rtfs[0], rtfs[1], ' | '.join(names[m] for m in modes)),
             '|---|' + '---|' * len(modes)]

    def row(label, fmt):
        cells = []
        for m in modes:
            r = results[m]
            try:
                cells.append(fmt(r))
            except (KeyError, TypeError):
                cells.append('-')
        lines.append('| %s | %s |' % (label, ' | '.join(cells)))
    for f in rtfs:
        row('time to formation at %g×, median (worst), s simulated' % f,
            lambda r, f=f: '%.2f (%.2f)' % (r['time_%g' % f]['median'], r['time_%g' % f]['worst']))
    row('one seed\'s two times: largest difference, s (share of the time)',
        lambda r: '**%.3f** (%.1f %%)' % (r['diff_worst'], 100 * r['rel_worst']))
    row('seeds with the same time at both factors (to the step)', lambda r: '%d of %d' % (r['same'], r['seeds'] - r['not_reached']))
    row('largest distance between one turtle\'s two tracks, median (worst), m',
        lambda r: '%.3f (**%.3f**)' % (r['deviation_median'], r['deviation_worst']))
    row('not reached', lambda r: '%d' % r['not_reached'])
    return '\n'.join(lines)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--seeds', type=int, default=20)
    ap.add_argument('--rtf', default='1,0', help='the two real-time factors, comma-separated')
    ap.add_argument('--modes', default='separate,one_process')
    ap.add_argument('--json', metavar='FILE')
    ap.add_argument('--out', metavar='FILE', help='also write the table (Markdown) there')
    ap.add_argument('extra', nargs='*', help='more roslaunch args')
    args = ap.parse_args()
    rtfs = [float(f) for f in args.rtf.split(',')]
    if len(rtfs) != 2:
        ap.error('--rtf: two factors, got %r' % args.rtf)
    modes = [m for m in args.modes.split(',') if m]
    bad = [m for m in modes if m not in MODES]
    if bad:
        ap.error('--modes: unknown %s (known: %s)' % (bad, ', '.join(MODES)))
    t0 = time.monotonic()
    results, raw = {}, {}
    for mode in modes:
        runs = raw[mode] = {}
        for seed in range(args.seeds):
            runs[seed] = {}
            for f in rtfs:
                limit = 200.0 if f == 0 or f >= 1 else 200.0 / f
                out = subprocess.run([sys.executable, __file__, '--one', str(seed), str(f), str(limit)]
                                     + MODES[mode] + args.extra, capture_output=True, text=True)
                try:
                    r = json.loads((out.stdout.strip().splitlines() or ['null'])[-1])
                except ValueError:
                    r = None
                runs[seed][f] = r
                print('%s seed %d at %gx: %s' % (mode, seed, f, 'not reached' if not r else
                                                  'reached in %.3f s, %d samples' % (r['reached_in'], len(r['track']))),
                      file=sys.stderr, flush=True)
        results[mode] = summarize(runs, rtfs)
    md = table(results, rtfs, args.seeds)
    print(md)
    print('\n%.0f s wall in all' % (time.monotonic() - t0))
    if args.out:
        commit = subprocess.run(['git', 'rev-parse', '--short', 'HEAD'], capture_output=True, text=True,
                                cwd=os.path.dirname(os.path.abspath(__file__))).stdout.strip()
        with open(args.out, 'w') as f:
            f.write('# Determinism: the same seeds at %g× and at %g×\n\n' % tuple(rtfs)
                    + 'Produced on %s (%d cores, load average %.1f at the end, commit %s, %.0f s wall) by '
                    '`/usr/bin/python3 bench/determinism.py %s`. Not a pass/fail test; the module docstring '
                    'says what each row is.\n\n' % (time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime()),
                                                   os.cpu_count(), os.getloadavg()[0], commit or '?',
                                                   time.monotonic() - t0, ' '.join(sys.argv[1:]))
                    + md + '\n')
    if args.json:
        with open(args.json, 'w') as f:
            json.dump({'bench': 'determinism', 'rtf': rtfs, 'seeds': args.seeds, 'extra': args.extra,
                       'results': results, 'wall_s': time.monotonic() - t0, 'markdown': md}, f, indent=1)
    return 0 if all(r.get('not_reached') == 0 for r in results.values()) else 1


if __name__ == '__main__':
    if len(sys.argv) > 1 and sys.argv[1] == '--one':
        res = one_run(int(sys.argv[2]), float(sys.argv[3]), sys.argv[5:], float(sys.argv[4]))
        print(json.dumps(res))
        sys.exit(0 if res else 1)
    sys.exit(main())
