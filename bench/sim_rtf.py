#!/usr/bin/env python3
"""Benchmark: real-time factor headless_turtlesim reaches at ~real_time_factor 0, by turtle count.

Run as `/usr/bin/python3 bench/sim_rtf.py [--seconds S] [--counts 4,20,100] [--subscribed] [--public-api] [--profile DIR] [--json FILE]`
after sourcing devel/setup.bash. It starts its own roscore on a free port, runs the simulator
with /use_sim_time true and ~random_spawn {count: N}, idle and then driven (one client
publishing cmd_vel to every turtle at 50 Hz of wall time; with --subscribed it also subscribes
to every pose), measures simulated seconds per wall second from /clock, prints a Markdown table
and stops everything it started, by PID (--json also writes the figures to FILE). --profile DIR profiles the simulator's step thread
(cProfile, via HEADLESS_TURTLESIM_PROFILE) and leaves one .prof file per run there.
"""
import argparse
import json
import os
import signal
import socket
import subprocess
import sys
import time

from formation_common.processes import free_port


def stop(proc, timeout=10.0):
    """SIGINT, then SIGKILL if it does not go: only the process we started."""
    if proc.poll() is None:
        proc.send_signal(signal.SIGINT)
        try:
            proc.wait(timeout)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--seconds', type=float, default=5.0, help='wall seconds measured per run')
    ap.add_argument('--counts', default='4,20,100')
    ap.add_argument('--subscribed', action='store_true', help='the driver also subscribes to every pose')
    ap.add_argument('--public-api', action='store_true',
                    help='the simulator without its rospy internals (~rospy_internals false), to measure them')
    ap.add_argument('--profile', metavar='DIR', help='run the simulator under cProfile, .prof files here')
    ap.add_argument('--json', metavar='FILE', help='also write the figures there')
    args = ap.parse_args()
    counts = [int(c) for c in args.counts.split(',')]

    port = free_port()
    os.environ['ROS_MASTER_URI'] = 'http://127.0.0.1:%d' % port
    os.environ.setdefault('ROS_HOSTNAME', '127.0.0.1')
    log = open(os.devnull, 'w')
    core = subprocess.Popen(['roscore', '-p', str(port)], stdout=log, stderr=log)
    procs = []
    try:
        import rosgraph
        import rospkg
        import rospy
        deadline = time.monotonic() + 30
        while not rosgraph.is_master_online():
            if time.monotonic() > deadline:
                sys.exit('roscore did not start')
            time.sleep(0.2)
        rospy.set_param('/use_sim_time', True)
        rospy.init_node('sim_rtf_bench', disable_signals=True)
        pkg = rospkg.RosPack().get_path('headless_turtlesim')
        driver = os.path.join(pkg, 'test', 'cmd_driver.py')
        rows = []
        for n in counts:
            row = [n]
            for driven in (False, True):
                rospy.set_param('/turtlesim/real_time_factor', 0.0)
                rospy.set_param('/turtlesim/rospy_internals', not args.public_api)
                rospy.set_param('/turtlesim/random_spawn', {'count': n, 'seed': 1})
                env = dict(os.environ)
                if args.profile:
                    os.makedirs(args.profile, exist_ok=True)
                    env['HEADLESS_TURTLESIM_PROFILE'] = os.path.join(
                        os.path.abspath(args.profile), 'turtlesim_%d_%s.prof' % (n, 'driven' if driven else 'idle'))
                sim = subprocess.Popen(['rosrun', 'headless_turtlesim', 'turtlesim_node'], env=env,
                                       stdout=log, stderr=log)
                procs.append(sim)
                drv = None
                if driven:
                    drv = subprocess.Popen(['/usr/bin/python3', driver, '_count:=%d' % n,
                                            '_subscribe:=%s' % args.subscribed], stdout=log, stderr=log)
                    procs.append(drv)
                while rospy.get_time() < 2.0:           # up, every turtle spawned, warmed up
                    time.sleep(0.05)
                t0w, t0 = time.monotonic(), rospy.get_time()
                time.sleep(args.seconds)
                rtf = (rospy.get_time() - t0) / (time.monotonic() - t0w)
                row.append(rtf)
                for p in (drv, sim):
                    if p is not None:
                        stop(p)
                        procs.remove(p)
                # The simulator is gone: forget its clock so the next run's warm-up wait starts at 0.
                rospy.rostime._set_rostime(rospy.Time(0))
            rows.append(row)
        load = os.getloadavg()[0]
        lines = ['| turtles | idle (x real time) | driven (x real time) |', '|---:|---:|---:|']
        lines += ['| %d | %.1f | %.1f |' % (n, idle, drv) for n, idle, drv in rows]
        print('\n'.join(lines))
        print('\n%s, %d CPUs, load average %.2f, %.0f s per run, real_time_factor 0%s%s.' % (
            socket.gethostname(), os.cpu_count(), load, args.seconds,
            ', driver subscribed to every pose' if args.subscribed else '',
            ', public rospy API only' if args.public_api else ''))
        if args.json:
            with open(args.json, 'w') as f:
                json.dump({'bench': 'sim_rtf', 'seconds': args.seconds, 'subscribed': args.subscribed,
                       'public_api': args.public_api,
                           'load_average': load, 'markdown': '\n'.join(lines),
                           'rows': [{'turtles': n, 'idle_rtf': idle, 'driven_rtf': drv} for n, idle, drv in rows]},
                          f, indent=1)
    finally:
        for p in procs:
            stop(p)
        stop(core)


if __name__ == '__main__':
    main()
