"""Tests of the bag plotting tool on a synthetic bag (no turtlesim package or ROS master needed).
"""
import json
import math
import os
import struct
import subprocess

import genpy
import genpy.dynamic
import pytest
import rosbag
from geometry_msgs.msg import PoseStamped, Twist
from std_msgs.msg import Float64, String

from rosbag_tests import plot as plot_bag

SCRIPT = os.path.join(os.path.dirname(os.path.abspath(__file__)), '..', '..', 'scripts', 'plot_bag')
Pose = genpy.dynamic.generate_dynamic(
    'turtlesim/Pose',
    'float32 x\nfloat32 y\nfloat32 theta\n\nfloat32 linear_velocity\nfloat32 angular_velocity',
)['turtlesim/Pose']

T0 = 100.0  # bag times start away from zero, as with a real /clock
STARTS = [(1.0, 1.0), (9.5, 2.0), (8.0, 9.0), (2.5, 7.0)]
SQUARE = [(3.0, 3.0), (8.0, 3.0), (8.0, 8.0), (3.0, 8.0)]          # reached at t = 5 s
SQUARE2 = [(4.0, 4.0), (7.0, 4.0), (7.0, 7.0), (4.0, 7.0)]         # reached at t = 10 s


def _lerp(a, b, s):
    return a[0] + (b[0] - a[0]) * s, a[1] + (b[1] - a[1]) * s


def _event(bag, t, **ev):
    ev['t'] = t
    bag.write('/scenario/events', String(data=json.dumps(ev)), t=genpy.Time.from_sec(T0 + t))


def make_bag(path):
    """4 turtles drive to SQUARE by t=5 s, shrink to SQUARE2 by t=10 s, every 16 ms."""
    with rosbag.Bag(str(path), 'w') as bag:
        _event(bag, 0.0, series=1, step=1, kind='start', what='drive to square')
        for k in range(0, 751):  # 0 .. 12 s
            t = k * 0.016
            stamp = genpy.Time.from_sec(T0 + t)
            for i in range(4):
                if t <= 5.0:
                    x, y = _lerp(STARTS[i], SQUARE[i], t / 5.0)
                elif t <= 10.0:
                    x, y = _lerp(SQUARE[i], SQUARE2[i], (t - 5.0) / 5.0)
                else:
                    x, y = SQUARE2[i]
                bag.write('/turtle%d/pose' % i, Pose(x=x, y=y, theta=i * math.pi / 2), t=stamp)
                if k % 10 == 0:  # the other topics a real series records, at a lower rate
                    bag.write('/turtle%d/cmd_vel' % i, Twist(), t=stamp)
                    bag.write('/turtle%d/robot_pose' % i, PoseStamped(), t=stamp)
                    bag.write('/turtle%d/goal' % i, PoseStamped(), t=stamp)
            if k % 10 == 0:
                bag.write('/formation_stabilization/shape_error', Float64(data=1.0), t=stamp)
            if k == 312:  # 4.992 s: first sample at/before the nominal 5 s
                _event(bag, 5.0, series=1, step=1, kind='done', what='square reached')
                _event(bag, 5.0, series=1, step=2, kind='start', what='shrink square')
            if k == 625:  # 10.0 s
                _event(bag, 10.0, series=1, step=2, kind='done', what='square shrunk')
        # A pose-named topic of the wrong type must not be taken for a turtle.
        bag.write('/decoy/pose', PoseStamped(), t=genpy.Time.from_sec(T0 + 12.0))
        _event(bag, 12.0, series=1, kind='summary', ok=True)
    return path


def png_size(path):
    with open(path, 'rb') as f:
        head = f.read(24)
    assert head[:8] == b'\x89PNG\r\n\x1a\n', 'not a PNG signature'
    assert head[12:16] == b'IHDR'
    return struct.unpack('>II', head[16:24])


def run_script(*args):
    env = dict(os.environ, PATH='/usr/bin:/bin:' + os.environ.get('PATH', ''))
    return subprocess.run(['/usr/bin/python3', SCRIPT] + [str(a) for a in args],
                          capture_output=True, text=True, env=env, timeout=120)


def test_plot_writes_valid_png(tmp_path):
    bag = make_bag(tmp_path / 'series1.bag')
    out = tmp_path / 'series1.png'
    plot_bag.plot(str(bag), str(out))
    assert out.is_file()
    assert out.stat().st_size > 20 * 1024
    w, h = png_size(out)
    assert (w, h) == (int(plot_bag.FIGSIZE[0] * plot_bag.DPI), int(plot_bag.FIGSIZE[1] * plot_bag.DPI))


def test_load_agents_events_and_formation(tmp_path):
    agents, tracks, events = plot_bag.load(str(make_bag(tmp_path / 's.bag')))
    assert agents == ['turtle0', 'turtle1', 'turtle2', 'turtle3']  # decoy excluded
    assert all(len(tracks[a]) == 751 for a in agents)
    done = [(t, ev) for t, ev in events if ev['kind'] == 'done']
    assert [ev['step'] for _, ev in done] == [1, 2]
    # The outlines must go through the squares the turtles actually formed.
    for (t, _), square in zip(done, (SQUARE, SQUARE2)):
        for a, corner in zip(agents, square):
            assert plot_bag.position_at(tracks[a], t) == pytest.approx(corner, abs=0.05)
    assert plot_bag.default_title('/x/series1.bag', events).endswith('ok')


def test_natural_sort():
    names = ['turtle10', 'turtle2', 'turtle1', 'turtle0']
    assert sorted(names, key=plot_bag.natural_key) == ['turtle0', 'turtle1', 'turtle2', 'turtle10']


def test_script_success_with_title(tmp_path):
    bag = make_bag(tmp_path / 's.bag')
    out = tmp_path / 'o.png'
    r = run_script(bag, out, '--title', 'Series 1')
    assert r.returncode == 0, r.stderr
    assert png_size(out) == (int(plot_bag.FIGSIZE[0] * plot_bag.DPI), int(plot_bag.FIGSIZE[1] * plot_bag.DPI))


def _assert_one_line_failure(r, needle):
    assert r.returncode == 1
    assert 'Traceback' not in r.stderr
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and needle in lines[0], r.stderr


def test_script_no_pose_topics(tmp_path):
    bag = tmp_path / 'empty.bag'
    with rosbag.Bag(str(bag), 'w') as b:
        b.write('/formation_stabilization/shape_error', Float64(data=0.5), t=genpy.Time(1))
    out = tmp_path / 'o.png'
    _assert_one_line_failure(run_script(bag, out), 'no turtlesim/Pose topics')
    assert not out.exists()


def test_script_missing_bag(tmp_path):
    _assert_one_line_failure(run_script(tmp_path / 'nope.bag', tmp_path / 'o.png'),
                             'no such bag file')


def test_script_corrupt_bag(tmp_path):
    bag = tmp_path / 'corrupt.bag'
    bag.write_bytes(b'not a bag at all\n' * 64)
    _assert_one_line_failure(run_script(bag, tmp_path / 'o.png'), 'cannot read bag')
