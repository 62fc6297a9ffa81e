#!/usr/bin/env python3
"""Time to formation of square.launch (simulated seconds) over many seeds, against a lower bound:
each turtle turning toward its final slot at max_angular, then driving straight to it at
max_linear (first_turn_then_move.control.min_time_to_goal); the formation's time is bounded
below by its slowest turtle.

Run after `make build` and sourcing devel/setup.bash:
    /usr/bin/python3 bench/time_to_formation.py [--seeds 20] [--launch square.launch] [--rtf 20]
        [--json FILE] [--max-wall S] [roslaunch args...]
Time is the formation node's own reached_in (its ~status): from its first update (every agent's
pose in) to the first moment the shape error comes under the tolerance and then stays there 1 s.
--json also writes the figures to FILE.
"""
import argparse
import json
import statistics
import sys
import time

import numpy as np

from first_turn_then_move.control import DEFAULTS, min_time_to_goal
from formation_stabilization import algorithm
from formation_testbed.placement import spawn_poses
from formation_common.processes import start_roslaunch, stop_roslaunch, wait_for_launch


def one_run(launch, seed, rtf, extra, wall_limit=120.0):
    import rospy
    from turtlesim.msg import Pose
    proc = start_roslaunch(['formation_stabilization', launch, 'seed:=%d' % seed, 'real_time_factor:=%g' % rtf]
                           + extra, quiet=True)
    try:
        deadline = time.monotonic() + wall_limit
        if not wait_for_launch(proc):
            return None
        rospy.init_node('bench_ttf', anonymous=True, disable_signals=True)
        from formation_common.status import StatusWatcher, positions
        watcher = StatusWatcher('/formation_stabilization/status')
        st = watcher.wait(wall_timeout=max(0.0, deadline - time.monotonic()))
        if st is None:
            return None
        agents = list(st.agents)
        last = {}
        subs = [rospy.Subscriber('/%s/pose' % a, Pose, lambda m, i=i: last.__setitem__(i, (m.x, m.y)))
                for i, a in enumerate(agents)]
        # the formation node's own judgement (shape error under tolerance, held 1 s)
        st = watcher.wait(lambda s: s.reached, wall_timeout=max(0.0, deadline - time.monotonic()))
        watcher.close()
        if st is None or len(last) < len(agents):
            return None
        final = np.array([last[i] for i in range(len(agents))])
        assert algorithm.shape_error(final, np.array(positions(st)), algorithm.rotation_2d(st.theta)) < 0.1 + 1e-3
        for s in subs:
            s.unregister()
        start = spawn_poses(len(agents), seed)
        bound = max(min_time_to_goal(x, y, th, gx, gy, DEFAULTS['max_linear'], DEFAULTS['max_angular'])
                    for (x, y, th), (gx, gy) in zip(start, final))
        return st.reached_in, bound
    finally:
        stop_roslaunch(proc)
        import rospy
        rospy.signal_shutdown('run done')


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--seeds', type=int, default=20)
    ap.add_argument('--launch', default='square.launch')
    ap.add_argument('--rtf', type=float, default=20.0)
    ap.add_argument('--json', metavar='FILE', help='also write the figures there')
    ap.add_argument('--max-wall', type=float, metavar='S',
                    help='start no new seed after S wall seconds (the figures say how many ran)')
    ap.add_argument('extra', nargs='*', help='more roslaunch args, e.g. lossy:=true')
    args = ap.parse_args()
    rows = []
    t0 = time.monotonic()
    for seed in range(args.seeds):
        if args.max_wall is not None and rows and time.monotonic() - t0 > args.max_wall:
            print('--max-wall %.0f s reached: %d of %d seeds run' % (args.max_wall, len(rows), args.seeds))
            break
        # one process per run: rospy cannot re-init a node in the same process
        import subprocess
        out = subprocess.run([sys.executable, __file__, '--one', str(seed), args.launch, str(args.rtf)] + args.extra,
                             capture_output=True, text=True)
        vals = (out.stdout.strip().splitlines() or [''])[-1].split()
        if len(vals) != 2:
            print('seed %d: not reached (%s)' % (seed, out.stderr.strip().splitlines()[-1:] or '?'))
            rows.append(None)
            continue
        t, b = float(vals[0]), float(vals[1])
        rows.append((t, b))
        print('seed %2d: %.1f s simulated, lower bound %.1f s, ratio %.2f' % (seed, t, b, t / b), flush=True)
    ok = [r for r in rows if r]
    ratios = [t / b for t, b in ok]
    summary = None
    lines = []
    if ok:
        summary = {'time_median': statistics.median(t for t, _ in ok), 'time_worst': max(t for t, _ in ok),
                   'bound_median': statistics.median(b for _, b in ok), 'bound_worst': max(b for _, b in ok),
                   'ratio_median': statistics.median(ratios), 'ratio_worst': max(ratios)}
        lines = ['| %s, %d seeds | median | worst |' % (args.launch, len(rows)), '|---|---|---|',
                 '| time to formation (s, simulated) | %.1f | %.1f |' % (summary['time_median'], summary['time_worst']),
                 '| lower bound (s) | %.1f | %.1f |' % (summary['bound_median'], summary['bound_worst']),
                 '| ratio to the bound | %.2f | %.2f |' % (summary['ratio_median'], summary['ratio_worst']),
                 '| not reached | %d | |' % (len(rows) - len(ok))]
        print('\n' + '\n'.join(lines))
    if args.json:
        with open(args.json, 'w') as f:
            json.dump({'bench': 'time_to_formation', 'launch': args.launch, 'rtf': args.rtf, 'extra': args.extra,
                       'seeds': len(rows), 'seeds_asked': args.seeds, 'not_reached': len(rows) - len(ok),
                       'summary': summary, 'wall_s': time.monotonic() - t0,
                       'runs': [None if r is None else {'seed': i, 'time': r[0], 'bound': r[1]}
                                for i, r in enumerate(rows)], 'markdown': '\n'.join(lines)}, f, indent=1)
    if not ok:
        return 1
    return 0 if len(ok) == len(rows) else 1


if __name__ == '__main__':
    if len(sys.argv) > 1 and sys.argv[1] == '--one':
        res = one_run(sys.argv[3], int(sys.argv[2]), float(sys.argv[4]), sys.argv[5:])
        if res:
            print('%.3f %.3f' % res)
        sys.exit(0 if res else 1)
    sys.exit(main())
