#!/usr/bin/env python3
"""make demo: roslaunch formation_stabilization square.launch, accelerated, until the report's
square is reached; then a PNG snapshot of the canvas, and a clean stop.

It runs the robot side as one process (`one_process:=true`, the pipelined lockstep), which keeps
an asked 20x (bench/results.md: 20x asked, 20x measured); `--separate` runs the default launch
(one process per node), whose ceiling on two cores is about 9-12x: asked 20x, it runs 8-11x.

It uses a private ROS master on a free port (roslaunch starts it), so it does not disturb a
master the user already runs, and stops everything it started.
"""
import argparse
import os
import sys
import time

from formation_common.processes import start_roslaunch, stop_roslaunch, wait_for_launch


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--out', default='out', help='folder of the snapshot (default out/)')
    ap.add_argument('--seed', type=int, default=0)
    ap.add_argument('--real-time-factor', type=float, default=20.0)
    ap.add_argument('--launch', default='square.launch')
    ap.add_argument('--wall-limit', type=float, default=120.0)
    ap.add_argument('--separate', action='store_true',
                    help='the default launch (one process per node) instead of one_process:=true')
    args = ap.parse_args()
    out = os.path.abspath(args.out)
    os.makedirs(out, exist_ok=True)
    png = os.path.join(out, os.path.splitext(args.launch)[0] + '.png')
    launch = start_roslaunch(['formation_stabilization', args.launch, 'seed:=%d' % args.seed,
                              'real_time_factor:=%g' % args.real_time_factor, 'snapshot_path:=%s' % png,
                              'one_process:=%s' % ('false' if args.separate else 'true')])
    try:
        return watch(launch, png, args.wall_limit)
    finally:
        stop_roslaunch(launch)


def watch(launch, png, wall_limit):
    import rospy
    from std_srvs.srv import Trigger
    deadline = time.monotonic() + wall_limit
    if not wait_for_launch(launch):
        print('demo: roslaunch did not come up', file=sys.stderr)
        return 1
    rospy.init_node('demo_watch', disable_signals=True)
    from formation_common.status import StatusWatcher
    watcher = StatusWatcher('/formation_stabilization/status')
    st = watcher.wait(lambda s: s.reached or launch.poll() is not None, max(0.0, deadline - time.monotonic()))
    if st is None or not st.reached:
        last = watcher.latest()
        print('demo: square not reached (last shape error %s)' % (last and round(last.shape_error, 3)), file=sys.stderr)
        return 1
    rospy.wait_for_service('/turtlesim/snapshot', timeout=10)
    r = rospy.ServiceProxy('/turtlesim/snapshot', Trigger)()
    print('\ndemo: %s reached in %.1f s simulated (shape error %.3f m); snapshot: %s (%s)\n'
          % (st.formation, st.reached_in, st.shape_error, png, r.message))
    return 0 if r.success else 1


if __name__ == '__main__':
    sys.exit(main())
