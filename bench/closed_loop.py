#!/usr/bin/env python3
"""Benchmark: the whole closed loop (square.launch) by team size, at real_time_factor 0.

Run after `make build` and sourcing devel/setup.bash:
    /usr/bin/python3 bench/closed_loop.py [--counts 4,10,20,50,100] [--runs 1] [--seed 0]
        [--one-process] [--spacing M] [--rtf F] [--max-wall S] [--json FILE] [roslaunch args...]
For each team size n it writes a formation config (turtle0..turtle{n-1}, the complete graph
with a_ij = 1/(n-1), h = 0.25, a circle of radius 3 m; for n = 4 that is a square; with --spacing M
no two slots closer than M: a larger circle, a grid beyond the world), runs
`square.launch config:=FILE real_time_factor:=F seed:=SEED` (F: --rtf, default 0) (with `one_process:=true` when
--one-process) on a private master, and measures, from a client node of its own:
  start-up    wall seconds from starting roslaunch to the formation node's first update (every
              agent spawned and its pose in: ~status started);
  formation   simulated seconds from that update to the formation reached (~status reached_in: the
              shape error under 0.1 m, held 1 s), and the same against the lower bound of
              first_turn_then_move.control.min_time_to_goal from each spawn pose to its slot; a run
              not reached within its wall limit (120 + 3 n s) ends there, and every figure below
              is over the time it ran ("not reached in S", S simulated seconds);
  rtf         simulated seconds per wall second between those two moments;
  ceiling     the design's floor as a speed: the cores times 16 ms over the CPU one simulated
              step takes (the profile's total): the factor with every core busy and no wait;
  cpu         CPU seconds (user + system) of every process of the launch (master, roslaunch,
              every node) from start to the formation reached, and that per wall second;
  memory      the sum of every process's peak resident set (VmHWM), MB;
  latency     from a simulator pose to the cmd_vel it causes, on two sampled turtles: for each
              cmd_vel the client sees, the newest robot_pose it had seen (pose_conv stamps it
              with the simulated time of the pose): simulated and wall seconds, median and
              99th percentile;
  stale       warnings with "stale" or "silent" in them on /rosout_agg during the run;
  profile     CPU milliseconds per simulated step (16 ms) of each kind of process (pose_conv,
              first_turn_then_move, robot_nodes, turtlesim, formation_stabilization, rosmaster...;
              every agent's summed) from the first update to the formation reached: where the
              time of a step goes (this client's own process, which also takes every /clock and
              two turtles' poses and commands, is not counted).
Each run is a process of its own (rospy cannot re-init a node). Prints a Markdown table.
"""
import argparse
import bisect
import json
import os
import subprocess
import sys
import tempfile
import threading
import time

import numpy as np
import yaml

from first_turn_then_move.control import DEFAULTS, min_time_to_goal
from formation_testbed.placement import spawn_poses
from formation_stabilization.config import WALL_MARGIN
from headless_turtlesim.kinematics import WORLD
from formation_common.processes import (alive, free_port, launch_processes, stop_roslaunch,
                                                      wait_for_launch)

RADIUS = 3.0
DT = 0.016          # turtlesim's step, simulated s
CLK_TCK = os.sysconf('SC_CLK_TCK')
CORES = os.cpu_count()


def circle_config(n, spacing=None):
    """The complete graph (a_ij = 1/(n-1)) and a circle of radius RADIUS, as the node's params.

    With ``spacing`` (m): no two slots closer than that, as a safety filter needs (the formation
    node refuses slots closer than the safety distance and warns under twice it): the circle's
    radius grows to n * spacing / 2 pi, and a team whose circle would not fit turtlesim's world
    (WALL_MARGIN from each wall, as the formation node checks) takes a square grid that spacing apart, centred, row after row."""
    a = [[0.0 if i == j else 1.0 / (n - 1) for j in range(n)] for i in range(n)]
    radius = RADIUS if spacing is None else max(RADIUS, n * spacing / (2 * np.pi))
    room = WORLD - 2 * WALL_MARGIN
    if 2 * radius <= room:
        ang = [2 * np.pi * k / n for k in range(n)]
        slots = [(radius * float(np.cos(t)), radius * float(np.sin(t))) for t in ang]
    else:
        cols = int(np.ceil(np.sqrt(n)))
        if (cols - 1) * spacing > room:
            raise SystemExit('%d turtles %.2f m apart do not fit the world' % (n, spacing))
        slots = [((k % cols) * spacing, (k // cols) * spacing) for k in range(n)]
        mid = np.mean(slots, axis=0)
        slots = [(float(x - mid[0]), float(y - mid[1])) for x, y in slots]
    circle = [[round(x, 6), round(y, 6)] for x, y in slots]
    return {'agents': ['turtle%d' % k for k in range(n)], 'adjacency': a, 'formations': {'circle': circle},
            'formation': 'circle', 'h': 0.25}


def cpu_seconds(pid):
    """utime + stime of process ``pid`` (s); OSError when it is gone."""
    with open('/proc/%d/stat' % pid) as f:
        fields = f.read().rsplit(')', 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / CLK_TCK


def proc_stats(procs):
    """(CPU seconds, sum of peak RSS in MB) of the processes still alive."""
    cpu, rss = 0.0, 0.0
    for pid, _ in alive(procs):
        try:
            cpu += cpu_seconds(pid)
            with open('/proc/%d/status' % pid) as f:
                for line in f:
                    if line.startswith('VmHWM:'):
                        rss += int(line.split()[1]) / 1024.0
        except (OSError, IndexError, ValueError):
            pass
    return cpu, rss


def node_label(pid):
    """What a process of the launch is, for the per-node profile: its node name without the agent
    namespace (``pose_conv``, ``first_turn_then_move``, ``robot_nodes``...), or its program."""
    try:
        with open('/proc/%d/cmdline' % pid) as f:
            argv = f.read().split('\0')
    except OSError:
        return None
    for a in argv:
        if a.startswith('__name:='):
            return a[len('__name:='):]
    for a in argv[:3]:
        base = os.path.basename(a)
        if base in ('rosmaster', 'roslaunch', 'rosout'):
            return base
    return os.path.basename(argv[0]) if argv else None


def cpu_by_node(procs):
    """{label: CPU seconds} of the processes still alive, summed over processes of one label."""
    out = {}
    for pid, _ in alive(procs):
        label = node_label(pid)
        try:
            out[label] = out.get(label, 0.0) + cpu_seconds(pid)
        except (OSError, IndexError, ValueError):
            continue
    return out


def pct(values, q):
    return float(np.percentile(values, q)) if values else None


def one_run(n, seed, extra, wall_limit, rtf=0.0, spacing=None):
    import rospy
    from geometry_msgs.msg import PoseStamped, Twist
    from rosgraph_msgs.msg import Clock, Log
    from turtlesim.msg import Pose
    fd, cfg_path = tempfile.mkstemp(prefix='closed_loop_%d_' % n, suffix='.yaml')
    with os.fdopen(fd, 'w') as f:
        yaml.safe_dump(circle_config(n, spacing), f, default_flow_style=None)
    os.environ['ROS_MASTER_URI'] = 'http://127.0.0.1:%d' % free_port()
    t_launch = time.monotonic()
    proc = subprocess.Popen(['roslaunch', '--disable-title', 'formation_stabilization', 'square.launch',
                             'config:=' + cfg_path, 'real_time_factor:=%g' % rtf, 'seed:=%d' % seed] + extra,
                            start_new_session=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    procs = set()
    try:
        deadline = t_launch + wall_limit
        if not wait_for_launch(proc, timeout=wall_limit):
            return {'error': 'launch did not come up'}
        rospy.init_node('bench_closed_loop', anonymous=True, disable_signals=True)
        fs = '/formation_stabilization'
        stale = []
        rospy.Subscriber('/rosout_agg', Log, lambda m: stale.append(m.name) if m.level >= Log.WARN and (
            'stale' in m.msg or 'silent' in m.msg) else None, queue_size=None)
        clock_wall = ([], [])                 # simulated seconds and the wall time they came
        lock = threading.Lock()

        def on_clock(m):
            with lock:
                clock_wall[0].append(m.clock.to_sec())
                clock_wall[1].append(time.monotonic())
        sampled = ['turtle0', 'turtle%d' % (n // 2)]
        latest = {a: None for a in sampled}
        lat = []                              # (simulated s, wall s) per cmd_vel

        def on_pose(m, a):
            latest[a] = m.header.stamp.to_sec()

        def on_cmd(_m, a):
            s = latest[a]
            if s is None:
                return
            now_sim, now_wall = rospy.get_time(), time.monotonic()
            with lock:
                k = bisect.bisect_left(clock_wall[0], s)
                w = clock_wall[1][k] if k < len(clock_wall[0]) else None
            lat.append((now_sim - s, None if w is None else now_wall - w))
        rospy.Subscriber('/clock', Clock, on_clock, queue_size=None)
        for a in sampled:
            rospy.Subscriber('/%s/robot_pose' % a, PoseStamped, on_pose, a, queue_size=None)
            rospy.Subscriber('/%s/cmd_vel' % a, Twist, on_cmd, a, queue_size=None)
        from formation_common.status import StatusWatcher, started
        watcher = StatusWatcher(fs + '/status')
        if watcher.wait(started, wall_timeout=max(0.0, deadline - time.monotonic())) is None:
            return {'error': 'never started'}
        procs |= launch_processes(proc.pid)
        cpu_at_start = cpu_by_node(procs)
        t_start_wall, t_start_sim = time.monotonic(), rospy.get_time()
        startup = t_start_wall - t_launch
        lat.clear()
        stale_at_start = len(stale)
        st = None
        while st is None:
            if proc.poll() is not None:
                return {'error': 'the launch ended before the formation was reached', 'startup_s': startup}
            if time.monotonic() > deadline:
                break           # not reached: the figures of the run so far, reached false
            procs |= launch_processes(proc.pid)
            st = watcher.wait(lambda s: s.reached, wall_timeout=0.5)
        t_end_wall, t_end_sim = time.monotonic(), rospy.get_time()
        procs |= launch_processes(proc.pid)
        cpu_at_end = cpu_by_node(procs)
        cpu, rss = proc_stats(procs)
        steps = (t_end_sim - t_start_sim) / DT
        # CPU per simulated step, by node, while the formation forms (start-up excluded)
        per_step = {k: 1e3 * (v - cpu_at_start.get(k, 0.0)) / steps for k, v in cpu_at_end.items()
                    if steps > 0} if steps > 0 else {}
        reached_in = float(st.reached_in) if st is not None else None
        watcher.close()
        final = [rospy.wait_for_message('/turtle%d/pose' % k, Pose, timeout=30)
                 for k in range(n)]
        bound = max(min_time_to_goal(x, y, th, p.x, p.y, DEFAULTS['max_linear'], DEFAULTS['max_angular'])
                    for (x, y, th), p in zip(spawn_poses(n, seed), final))
        sims = [s for s, _ in lat]
        walls = [w for _, w in lat if w is not None]
        return {'turtles': n, 'seed': seed, 'startup_s': startup, 'reached': st is not None,
                'reached_in': reached_in, 'simulated_s': t_end_sim - t_start_sim, 'bound': bound,
                'ratio': reached_in / bound if reached_in is not None else None, 'rtf': (t_end_sim - t_start_sim) / (t_end_wall - t_start_wall),
                'cpu_s': cpu, 'cpu_per_wall_s': cpu / (t_end_wall - t_launch), 'peak_rss_mb': rss,
                'processes': len(procs), 'latency_sim_median': pct(sims, 50), 'latency_sim_p99': pct(sims, 99),
                'latency_wall_median': pct(walls, 50), 'latency_wall_p99': pct(walls, 99),
                'latency_samples': len(lat), 'cpu_ms_per_step': per_step,
                'cpu_ms_per_step_total': sum(per_step.values()), 'asked': rtf,
                # the design's floor: every core busy on the CPU a step needs
                'ceiling': CORES * DT * 1e3 / sum(per_step.values()) if sum(per_step.values()) else None,
                'stale_warnings': len(stale),
                'stale_warnings_after_start': len(stale) - stale_at_start, 'wall_s': t_end_wall - t_launch}
    finally:
        stop_roslaunch(proc)
        os.unlink(cfg_path)
        try:
            import rospy
            rospy.signal_shutdown('run done')
        except Exception:
            pass


def times(v):
    return 'n/a' if v is None else '%.0f×' % v if v >= 10 else '%.1f×' % v


def fmt(v, f):
    return 'n/a' if v is None else f % v


def table(rows, one_process):
    lines = ['| turtles | one_process | start-up (s) | real-time factor | ceiling (every core busy) | time to formation (s simulated) | '
             'ratio to the bound | CPU (s), per wall s | peak memory (MB, processes) | '
             'pose → cmd_vel latency, median / p99 (ms simulated) | (ms wall) | stale warnings |',
             '|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|']
    for n, r in rows:
        if not r or 'error' in r:
            lines.append('| %d | %s | %s | | | | | | | | | |' % (n, one_process, (r or {}).get('error', 'failed')))
            continue
        lines.append('| %d | %s | %.1f | %s | %s | %s | %s | %.0f, %.2f | %.0f (%d) | %s / %s | %s / %s | %d |' % (
            n, one_process, r['startup_s'], times(r['rtf']), times(r.get('ceiling')),
            '%.1f' % r['reached_in'] if r.get('reached_in') is not None else
            'not reached in %.0f' % r.get('simulated_s', float('nan')),
            fmt(r.get('ratio'), '%.2f'), r['cpu_s'], r['cpu_per_wall_s'], r['peak_rss_mb'], r['processes'],
            fmt(r['latency_sim_median'] and r['latency_sim_median'] * 1e3, '%.0f'),
            fmt(r['latency_sim_p99'] and r['latency_sim_p99'] * 1e3, '%.0f'),
            fmt(r['latency_wall_median'] and r['latency_wall_median'] * 1e3, '%.1f'),
            fmt(r['latency_wall_p99'] and r['latency_wall_p99'] * 1e3, '%.1f'), r['stale_warnings']))
    return '\n'.join(lines)


def profile_table(rows):
    """CPU per simulated step by node (ms), the heaviest first: where each figure's time goes."""
    labels = {}
    for _, r in rows:
        for k, v in ((r or {}).get('cpu_ms_per_step') or {}).items():
            labels[k] = max(labels.get(k, 0.0), v)
    order = sorted(labels, key=lambda k: -labels[k])
    if not order:
        return ''
    lines = ['| turtles | total | ' + ' | '.join(order) + ' |', '|---:|---:|' + '---:|' * len(order)]
    for n, r in rows:
        prof = (r or {}).get('cpu_ms_per_step')
        if not prof:
            continue
        lines.append('| %d | %.2f | ' % (n, sum(prof.values())) + ' | '.join(
            '%.2f' % prof[k] if k in prof else '' for k in order) + ' |')
    return '\n'.join(lines)


def median_run(runs):
    """The run with the median real-time factor (figures of one run stay consistent)."""
    ok = [r for r in runs if r and 'error' not in r]
    if not ok:
        return runs[0] if runs else None
    ok.sort(key=lambda r: r['rtf'])
    return ok[(len(ok) - 1) // 2]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--counts', default='4,10,20,50,100')
    ap.add_argument('--runs', type=int, default=1, help='runs per size (the median run is reported)')
    ap.add_argument('--seed', type=int, default=0)
    ap.add_argument('--one-process', action='store_true', help='pass one_process:=true to square.launch')
    ap.add_argument('--rtf', type=float, default=0.0, help='real_time_factor asked (0: as fast as it can)')
    ap.add_argument('--max-wall', type=float, metavar='S', help='start no new run after S wall seconds')
    ap.add_argument('--spacing', type=float, metavar='M',
                    help='slots at least M apart (a circle that grows, a grid beyond the world); '
                         'default: the 3 m circle')
    ap.add_argument('--json', metavar='FILE')
    ap.add_argument('extra', nargs='*', help='more roslaunch args')
    args = ap.parse_args()
    extra = list(args.extra) + (['one_process:=true'] if args.one_process else [])
    t0 = time.monotonic()
    rows, all_runs = [], {}
    for n in [int(c) for c in args.counts.split(',')]:
        runs = []
        for k in range(args.runs):
            if args.max_wall is not None and time.monotonic() - t0 > args.max_wall:
                break
            limit = 120.0 + 3.0 * n
            if args.max_wall is not None:     # the run in flight may overrun the budget by a minute
                limit = min(limit, max(60.0, args.max_wall - (time.monotonic() - t0) + 60.0))
            out = subprocess.run([sys.executable, __file__, '--one', str(n), str(args.seed + k), str(limit),
                                  str(args.rtf), str(args.spacing or 0)] + extra,
                                 capture_output=True, text=True)
            try:
                r = json.loads((out.stdout.strip().splitlines() or ['null'])[-1])
            except ValueError:
                r = {'error': 'crashed: %s' % (out.stderr.strip().splitlines()[-1:] or ['?'])[0][:80]}
            runs.append(r)
            print('n=%d seed %d: %s' % (n, args.seed + k, json.dumps(r)), file=sys.stderr, flush=True)
        if runs:
            all_runs[n] = runs
            rows.append((n, median_run(runs)))
    md = table(rows, 'yes' if args.one_process else 'no')
    prof = profile_table(rows)
    print(md)
    if prof:
        print('\nCPU per simulated step (ms, all processes of a kind summed), while the formation forms:\n')
        print(prof)
    if args.json:
        with open(args.json, 'w') as f:
            json.dump({'bench': 'closed_loop', 'one_process': args.one_process, 'seed': args.seed,
                       'spacing': args.spacing,
                       'runs_per_size': args.runs, 'extra': args.extra, 'load_average': os.getloadavg()[0],
                       'rows': [dict(r or {}, turtles=n) for n, r in rows],
                       'runs': {str(n): rs for n, rs in all_runs.items()}, 'markdown': md,
                       'profile_markdown': prof}, f, indent=1)
    return 0 if rows and all(r and 'error' not in r for _, r in rows) else 1


if __name__ == '__main__':
    if len(sys.argv) > 1 and sys.argv[1] == '--one':
        res = one_run(int(sys.argv[2]), int(sys.argv[3]), sys.argv[7:], float(sys.argv[4]), float(sys.argv[5]),
                      float(sys.argv[6]) or None)
        print(json.dumps(res))
        sys.exit(0 if res and 'error' not in res else 1)
    sys.exit(main())
