#!/usr/bin/env python3
"""rostest: with one_process:=true (the pipelined simulator and the goals' lockstep, both on by
default) the same seed gives the same trajectories at two speeds, to the last bit.

The checker runs square.launch twice, each on a private master of its own (in a subprocess of
this file: rospy initialises a node once per process), at real_time_factor 0 (as fast as it
can) and at 3x, and records /team_poses (every turtle's pose at every control period, stamped
with its simulated time) from the formation node's first update to one second past the
formation reached. The two runs must give the same time to formation, the same stamps
relative to the first update, and the same poses to 1e-9 m. Without the lockstep
(``lockstep_goals:=false``: each controller takes its latest goal, which comes before or after a
round as the processes happen to run) the tracks part (doc/pacing.md, section 15), and this
test fails: ``rostest formation_bringup lockstep.test lockstep_goals:=false``.

Args (rostest): seed (1), lockstep_goals (true).
"""
import json
import os
import subprocess
import sys
import time
import unittest

import rospy
import rostest

from formation_common.processes import run, start_roslaunch, stop_roslaunch, wait_for_launch

# One run: start-up (5-20 s on a loaded machine), then seed 1's 18.5 s of simulated time at 3x
# (6 s) or as fast as it can, paced: a loaded machine took 40 s. 180 s tells a stuck run apart.
RUN_LIMIT = 180.0
FACTORS = (0.0, 3.0)
EXACT = 1e-9      # m


def one_run(seed, rtf, extra, limit):
    """{'reached_in', 'track': [[t from the first update (ns), x0, y0, x1, y1, ...], ...]}, or
    {'error': ...}."""
    proc = start_roslaunch(['formation_stabilization', 'square.launch', 'seed:=%d' % seed, 'one_process:=true',
                            'real_time_factor:=%g' % rtf] + extra, quiet=True)
    try:
        deadline = time.monotonic() + limit
        if not wait_for_launch(proc):
            return {'error': 'the launch did not come up'}
        rospy.init_node('lockstep_run', anonymous=True, disable_signals=True)
        from formation_msgs.msg import TeamPoses
        from formation_common.status import StatusWatcher
        samples = []
        sub = rospy.Subscriber('/team_poses', TeamPoses, samples.append, queue_size=None)
        watcher = StatusWatcher('/formation_stabilization/status')
        st = watcher.wait(lambda s: s.reached, wall_timeout=max(0.0, deadline - time.monotonic()))
        if st is not None:
            end = st.reached_at + rospy.Duration(1.0)
            while time.monotonic() < deadline and (not samples or samples[-1].header.stamp < end):
                time.sleep(0.05)
        sub.unregister()
        watcher.close()
        if st is None:
            return {'error': 'formation not reached within %.0f s wall' % limit}
        agents, t0 = list(st.agents), st.started.to_nsec()
        track = []
        for m in samples:
            t = m.header.stamp.to_nsec()
            if t0 <= t <= end.to_nsec():
                where = dict(zip(m.names, m.poses))
                if all(a in where for a in agents):
                    track.append([t - t0] + [v for a in agents for v in (where[a].x, where[a].y)])
        return {'reached_in': st.reached_in, 'track': track}
    finally:
        stop_roslaunch(proc)
        rospy.signal_shutdown('run done')


def run_in_subprocess(seed, rtf, extra):
    try:
        out = run([sys.executable, os.path.abspath(__file__), '--one', str(seed), str(rtf)] + extra,
                  RUN_LIMIT + 60.0, capture_output=True, text=True)
    except subprocess.TimeoutExpired:
        return {'error': 'the run did not end within %.0f s' % (RUN_LIMIT + 60.0)}
    lines = out.stdout.strip().splitlines()
    try:
        return json.loads(lines[-1])
    except (IndexError, ValueError):
        return {'error': 'the run gave no result (exit %d): %s' % (out.returncode, out.stderr[-2000:])}


class Lockstep(unittest.TestCase):
    def test_the_same_trajectories_at_two_speeds(self):
        seed = int(rospy.get_param('~seed', 1))
        extra = ['lockstep_goals:=%s' % str(rospy.get_param('~lockstep_goals', True)).lower()]
        runs = {}
        for rtf in FACTORS:
            r = runs[rtf] = run_in_subprocess(seed, rtf, extra)
            self.assertNotIn('error', r, 'seed %d at real_time_factor %g: %s' % (seed, rtf, r.get('error')))
            rospy.loginfo('seed %d at %gx: reached in %.3f s, %d samples' % (seed, rtf, r['reached_in'], len(r['track'])))
        a, b = (runs[f] for f in FACTORS)
        self.assertGreater(len(a['track']), 50, 'too few samples to compare')
        ta, tb = {row[0]: row[1:] for row in a['track']}, {row[0]: row[1:] for row in b['track']}
        common = sorted(set(ta) & set(tb))
        worst, at = 0.0, None
        for t in common:
            d = max(abs(u - v) for u, v in zip(ta[t], tb[t]))
            if d > worst:
                worst, at = d, t
        rospy.loginfo('seed %d: %d common samples, largest difference %.3g m' % (seed, len(common), worst))
        self.assertEqual(a['reached_in'], b['reached_in'],
                         'time to formation %.3f s at %gx against %.3f s at %gx; tracks part by up to %.3g m'
                         % (a['reached_in'], FACTORS[0], b['reached_in'], FACTORS[1], worst))
        self.assertEqual(len(common), len(ta), 'the two runs sampled different steps from the first update')
        self.assertLessEqual(worst, EXACT, 'the tracks part by %.3g m, %.2f s after the first update'
                             % (worst, (at or 0) / 1e9))


if __name__ == '__main__':
    if len(sys.argv) > 1 and sys.argv[1] == '--one':
        print(json.dumps(one_run(int(sys.argv[2]), float(sys.argv[3]), sys.argv[4:], RUN_LIMIT)))
        sys.exit(0)
    rospy.init_node('lockstep_check')
    rostest.rosrun('formation_bringup', 'lockstep', Lockstep)
