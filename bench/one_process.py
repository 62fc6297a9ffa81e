#!/usr/bin/env python3
"""What one_process:=true saves: CPU, peak memory and start-up time of the robot-side nodes
(every agent's pose_conv and first_turn_then_move) as separate processes or in one robot_nodes
process, for teams of several sizes.

Run after `make build` and sourcing devel/setup.bash:
    /usr/bin/python3 bench/one_process.py [--sizes 4 10 20 50] [--runs 3] [--window 15]
        [--rtf 1] [--ticks] [--json FILE]
Each run starts formation.launch on a private master with a generated config of n agents (a
ring, each sensing its two neighbours on either side; a circle formation), and measures:
- start-up: wall seconds from starting roslaunch until every agent's pose has a robot-side
  subscriber and its cmd_vel a publisher (master's system state);
- CPU: utime + stime (/proc/PID/stat) summed over the robot-side processes during a window of
  ``--window`` wall seconds once all are up, as a share of one core;
- peak RSS: VmHWM summed over the robot-side processes at the end of the window.
Figures are medians over ``--runs`` runs. --ticks adds one_process with one tick loop per agent
(~tick per_agent) beside the default shared loop.
"""
import argparse
import json
import math
import os
import statistics
import sys
import tempfile
import time

import yaml

from formation_common.processes import launch_processes, start_roslaunch, stop_roslaunch

ROBOT_EXES = ('pose_conv_node', 'first_turn_then_move_node', 'robot_nodes')
TICK = os.sysconf('SC_CLK_TCK')


def config(n):
    """A ring of n agents (weights 1/4 on the two neighbours either side; complete below 6) and a
    circle formation of radius 3.5 m."""
    a = [[0.0] * n for _ in range(n)]
    for i in range(n):
        near = [j for j in range(n) if j != i] if n < 6 else [(i + k) % n for k in (-2, -1, 1, 2)]
        for j in near:
            a[i][j] = 1.0 / len(near)
    circle = [[round(3.5 * math.cos(2 * math.pi * i / n), 6), round(3.5 * math.sin(2 * math.pi * i / n), 6)]
              for i in range(n)]
    return {'agents': ['turtle%d' % i for i in range(n)], 'adjacency': a, 'formations': {'circle': circle},
            'formation': 'circle', 'h': 0.25, 'rate': 10.0, 'reached_tolerance': 0.1}


def launch_file(cfg_path, one_process, tick, rtf):
    tick_param = '<param name="/robot_nodes/tick" value="%s"/>' % tick if tick else ''
    return ('<launch>%s<include file="$(find formation_bringup)/launch/formation.launch">'
            '<arg name="config" value="%s"/><arg name="one_process" value="%s"/>'
            '<arg name="real_time_factor" value="%g"/></include></launch>\n'
            % (tick_param, cfg_path, 'true' if one_process else 'false', rtf))


def robot_side(pid_start):
    """(pid, start) of the launch's processes that run robot-side nodes."""
    out = []
    for pid, start in pid_start:
        try:
            with open('/proc/%d/cmdline' % pid, 'rb') as f:
                argv = f.read().split(b'\0')
        except OSError:
            continue
        if any(os.path.basename(a.decode(errors='replace')) in ROBOT_EXES for a in argv[:3]):
            out.append((pid, start))
    return out


def cpu_seconds(pid):
    with open('/proc/%d/stat' % pid) as f:
        fields = f.read().rsplit(')', 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / TICK


def peak_rss_mb(pid):
    with open('/proc/%d/status' % pid) as f:
        for line in f:
            if line.startswith('VmHWM:'):
                return int(line.split()[1]) / 1024.0
    return 0.0


def all_up(master, agents, one_process):
    try:
        pubs, subs, _ = master.getSystemState()
    except Exception:
        return False
    def robot(n):
        return n == '/robot_nodes' if one_process else n.endswith(('/pose_conv', '/first_turn_then_move'))
    pubs = {t: [n for n in ns if robot(n)] for t, ns in pubs}
    subs = {t: [n for n in ns if robot(n)] for t, ns in subs}
    return all(subs.get('/%s/pose' % a) and pubs.get('/%s/cmd_vel' % a) for a in agents)


def one_run(n, one_process, tick, window, rtf, limit=300.0):
    import rosgraph
    cfg = config(n)
    tmp = tempfile.mkdtemp(prefix='bench-one-process-')
    cfg_path = os.path.join(tmp, 'config.yaml')
    with open(cfg_path, 'w') as f:
        yaml.safe_dump(cfg, f)
    launch = os.path.join(tmp, 'bench.launch')
    with open(launch, 'w') as f:
        f.write(launch_file(cfg_path, one_process, tick, rtf))
    t0 = time.monotonic()
    proc = start_roslaunch([launch], quiet=True)
    try:
        master = rosgraph.Master('/bench_one_process')
        while not all_up(master, cfg['agents'], one_process):
            if time.monotonic() - t0 > limit or proc.poll() is not None:
                print('run failed: %s' % ('roslaunch exited' if proc.poll() is not None else 'not up in %.0f s' % limit),
                      file=sys.stderr)
                return None
            time.sleep(0.1)
        startup = time.monotonic() - t0
        procs = robot_side(launch_processes(proc.pid))
        before = sum(cpu_seconds(p) for p, _ in procs)
        w0 = time.monotonic()
        time.sleep(window)
        cpu = (sum(cpu_seconds(p) for p, _ in procs) - before) / (time.monotonic() - w0)
        rss = sum(peak_rss_mb(p) for p, _ in procs)
        return {'startup_s': startup, 'cpu_cores': cpu, 'peak_rss_mb': rss, 'processes': len(procs)}
    except OSError as e:     # a process gone meanwhile
        print('run failed: %s' % e, file=sys.stderr)
        return None
    finally:
        stop_roslaunch(proc)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--sizes', type=int, nargs='+', default=[4, 10, 20, 50])
    ap.add_argument('--runs', type=int, default=3)
    ap.add_argument('--window', type=float, default=15.0)
    ap.add_argument('--rtf', type=float, default=1.0)
    ap.add_argument('--ticks', action='store_true', help='also one_process with a tick loop per agent')
    ap.add_argument('--json')
    args = ap.parse_args()
    modes = [('separate', False, None), ('one_process', True, None)]
    if args.ticks:
        modes.append(('one_process, tick per agent', True, 'per_agent'))
    rows = []
    print('| agents | mode | processes | start-up (s) | CPU (cores) | peak RSS (MB) | runs |')
    print('|---:|---|---:|---:|---:|---:|---:|')
    for n in args.sizes:
        for name, one, tick in modes:
            runs = [r for r in (one_run(n, one, tick, args.window, args.rtf) for _ in range(args.runs)) if r]
            if not runs:
                print('| %d | %s | failed |' % (n, name))
                continue
            med = {k: statistics.median(r[k] for r in runs) for k in runs[0]}
            rows.append(dict(agents=n, mode=name, runs=len(runs), **med))
            print('| %d | %s | %d | %.1f | %.3f | %.0f | %d |' % (
                n, name, med['processes'], med['startup_s'], med['cpu_cores'], med['peak_rss_mb'], len(runs)))
            sys.stdout.flush()
    meta = {'date': time.strftime('%Y-%m-%d %H:%M'), 'cores': os.cpu_count(), 'load': os.getloadavg(),
            'window_s': args.window, 'rtf': args.rtf,
            'command': ' '.join(['/usr/bin/python3', 'bench/one_process.py'] + sys.argv[1:])}
    if args.json:
        with open(args.json, 'w') as f:
            json.dump({'meta': meta, 'rows': rows}, f, indent=1)
    print('load average at the end: %.1f %.1f %.1f' % os.getloadavg())


if __name__ == '__main__':
    main()
