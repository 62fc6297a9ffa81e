#!/usr/bin/env python3
"""make demo: roslaunch formation_stabilization square.launch, accelerated, until the report's
square is reached; then a PNG snapshot of the canvas, and a clean stop.

It uses a private ROS master on a free port (roslaunch starts it), so it does not disturb a
master the user already runs, and stops everything it started.
"""
import argparse
import os
import signal
import socket
import subprocess
import sys
import time


def free_port():
    s = socket.socket()
    s.bind(('127.0.0.1', 0))
    port = s.getsockname()[1]
    s.close()
    return port


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--out', default='out', help='folder of the snapshot (default out/)')
    ap.add_argument('--seed', type=int, default=0)
    ap.add_argument('--real-time-factor', type=float, default=20.0)
    ap.add_argument('--launch', default='square.launch')
    ap.add_argument('--wall-limit', type=float, default=120.0)
    args = ap.parse_args()
    out = os.path.abspath(args.out)
    os.makedirs(out, exist_ok=True)
    png = os.path.join(out, os.path.splitext(args.launch)[0] + '.png')
    env = dict(os.environ, ROS_MASTER_URI='http://127.0.0.1:%d' % free_port())
    os.environ.update(env)
    launch = subprocess.Popen(['roslaunch', '--disable-title', 'formation_stabilization', args.launch,
                               'seed:=%d' % args.seed, 'real_time_factor:=%g' % args.real_time_factor,
                               'snapshot_path:=%s' % png], env=env, start_new_session=True)
    try:
        return watch(launch, png, args.wall_limit)
    finally:
        stop(launch)


def watch(launch, png, wall_limit):
    import rospy
    from std_msgs.msg import Float64
    from std_srvs.srv import Trigger
    deadline = time.monotonic() + wall_limit
    while True:  # the master comes up with roslaunch
        try:
            rospy.init_node('demo_watch', disable_signals=True)
            break
        except Exception:  # master not up yet
            if time.monotonic() > deadline or launch.poll() is not None:
                print('demo: roslaunch did not come up', file=sys.stderr)
                return 1
            time.sleep(0.2)
    tol = rospy.get_param('/formation_stabilization/reached_tolerance', 0.1)
    state = {'below': None, 'err': None}

    def on_error(msg):
        state['err'] = msg.data
        now = rospy.get_time()
        state['below'] = (state['below'] or now) if msg.data < tol else None
    rospy.Subscriber('/formation_stabilization/shape_error', Float64, on_error)
    while time.monotonic() < deadline and launch.poll() is None:
        if state['below'] is not None and rospy.get_time() - state['below'] >= 1.0:
            break
        time.sleep(0.05)
    else:
        print('demo: square not reached (last shape error %s)' % state['err'], file=sys.stderr)
        return 1
    rospy.wait_for_service('/turtlesim/snapshot', timeout=10)
    r = rospy.ServiceProxy('/turtlesim/snapshot', Trigger)()
    print('\ndemo: square reached at t=%.1f s simulated (shape error %.3f m); snapshot: %s (%s)\n'
          % (rospy.get_time(), state['err'], png, r.message))
    return 0 if r.success else 1


def stop(launch):
    if launch.poll() is None:
        os.killpg(launch.pid, signal.SIGINT)
        try:
            launch.wait(timeout=20)
        except subprocess.TimeoutExpired:
            os.killpg(launch.pid, signal.SIGKILL)
            launch.wait()


if __name__ == '__main__':
    sys.exit(main())
