"""Tests of the bag plotting tool on a synthetic bag (no turtlesim package or ROS master needed).
"""
import math
import os
import struct

import genpy
import genpy.dynamic
import matplotlib.pyplot as plt
import numpy as np
import pytest
import rosbag
from geometry_msgs.msg import PoseStamped, Twist
from std_msgs.msg import Float64

from formation_common.processes import run
from formation_msgs.msg import ScenarioEvent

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


KINDS = {'start': ScenarioEvent.START, 'done': ScenarioEvent.DONE, 'summary': ScenarioEvent.SUMMARY}


def _event(bag, t, kind, **ev):
    msg = ScenarioEvent(kind=KINDS[kind], **ev)
    msg.header.stamp = genpy.Time.from_sec(t)
    bag.write('/scenario/events', msg, t=genpy.Time.from_sec(T0 + t))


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
    return run(['/usr/bin/python3', SCRIPT] + [str(a) for a in args],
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


# --- teleports and step labels -----------------------------------------------------------------

DT = 0.016   # the simulator's step


def write_bag(path, tracks, events=()):
    """A bag of ``tracks`` (name -> list of (t, x, y, theta, linear_velocity)) on /<name>/pose
    and ``events`` ((t, dict)) on /scenario/events, every time offset by T0."""
    with rosbag.Bag(str(path), 'w') as bag:
        rows = sorted((t, name, x, y, th, v) for name, tr in tracks.items() for t, x, y, th, v in tr)
        for t, name, x, y, th, v in rows:
            bag.write('/%s/pose' % name, Pose(x=x, y=y, theta=th, linear_velocity=v),
                      t=genpy.Time.from_sec(T0 + t))
        for t, ev in events:
            _event(bag, t, **ev)
    return path


def drive(t0, x, y, theta, speed, steps, stamps=None):
    """A turtle driving straight at ``speed`` m/s from (x, y), one sample per simulator step."""
    out = []
    for k in range(steps):
        t = t0 + k * DT if stamps is None else stamps[k]
        out.append((t, x + speed * k * DT * math.cos(theta), y + speed * k * DT * math.sin(theta),
                    theta, speed))
    return out


def teleport_bag(path, spawn_move=(2.0, 2.0, 1.0)):
    """turtle1 sits at turtlesim's default pose until spawn_agents moves it to ``spawn_move``,
    then drives; turtle2 is teleported 5 m mid-run; turtle3 drives at 10 m/s (commanded faster than
    the controller's limit: 0.16 m a step, more than JUMP_MARGIN) and is recorded with two samples
    stamped alike."""
    c = plot_bag.CENTER
    sx, sy, sth = spawn_move
    turtle1 = [(k * DT, c, c, 0.0, 0.0) for k in range(30)]
    turtle1 += drive(30 * DT, sx, sy, sth, 0.5, 200)
    turtle2 = drive(0.0, 8.0, 8.0, math.pi, 0.5, 100) + drive(100 * DT, 8.0, 3.0, math.pi, 0.5, 130)
    stamps = [k * DT for k in range(50)]
    stamps[21] = stamps[20]   # the recorder stamped two poses alike
    turtle3 = drive(0.0, 1.0, 9.0, 0.0, 10.0, 50, stamps)
    return write_bag(path, {'turtle1': turtle1, 'turtle2': turtle2, 'turtle3': turtle3})


def _drawn(fig):
    """{name: (path points (N, 2) with NaN rows between segments, start marker (x, y))}."""
    ax = fig.axes[0]
    paths = {l.get_label(): l for l in ax.lines if l.get_label().startswith('turtle')}
    starts = [l for l in ax.lines if l.get_marker() == 'o' and len(l.get_xdata()) == 1
              and l.get_markerfacecolor() == 'none']
    out = {}
    for name, line in paths.items():
        start, = [s for s in starts if s.get_markeredgecolor() == line.get_color()]
        out[name] = (np.column_stack([line.get_xdata(), line.get_ydata()]).astype(float),
                     (float(start.get_xdata()[0]), float(start.get_ydata()[0])))
    return out


def _longest_drawn_step(path):
    d = np.hypot(*np.diff(path, axis=0).T)
    return float(np.nanmax(d))


def restart_bag(path):
    """A simulator restart: turtle1 drives, is gone for 10 s (long enough to drive 5 m: only the
    spawner's known move tells), reappears at the default pose, and spawn_agents puts it back."""
    c = plot_bag.CENTER
    before = drive(0.0, 3.0, 3.0, 0.0, 0.5, 100)
    gap = 100 * DT + 10.0
    at_centre = [(gap + k * DT, c, c, 0.0, 0.0) for k in range(20)]
    x, y = before[-1][1:3]
    after = drive(gap + 20 * DT, x, y, 0.0, 0.5, 50)
    return write_bag(path, {'turtle1': before + at_centre + after})


def _figure_of(bag):
    fig = plot_bag.figure(str(bag))
    try:
        return _drawn(fig)
    finally:
        plt.close(fig)


def test_teleports_are_not_drawn_as_paths(tmp_path):
    drawn = _figure_of(teleport_bag(tmp_path / 't.bag'))
    path1, _ = drawn['turtle1']
    assert _longest_drawn_step(path1) < 0.05                  # no line from the centre to (2, 2)
    path2, _ = drawn['turtle2']
    assert _longest_drawn_step(path2) < 0.05                  # the 5 m jump is not a path
    assert np.isnan(path2).any(axis=1).sum() == 1             # two segments
    path3, _ = drawn['turtle3']                               # fast, and stamped alike: driven
    assert not np.isnan(path3).any()
    path1, _ = _figure_of(restart_bag(tmp_path / 'r.bag'))['turtle1']
    assert _longest_drawn_step(path1) < 0.05                  # nor to the centre and back


def test_start_marker_is_where_the_spawner_put_the_robot(tmp_path):
    drawn = _figure_of(teleport_bag(tmp_path / 't.bag'))
    assert drawn['turtle1'][1] == pytest.approx((2.0, 2.0), abs=1e-5)   # not the default pose
    assert drawn['turtle2'][1] == pytest.approx((8.0, 8.0), abs=1e-5)
    c = plot_bag.CENTER                                       # a move shorter than the margin
    drawn = _figure_of(teleport_bag(tmp_path / 'n.bag', spawn_move=(c + 0.05, c, 0.3)))
    assert drawn['turtle1'][1] == pytest.approx((c + 0.05, c), abs=1e-5)


def test_segments_of_a_teleport_bag(tmp_path):
    _, tracks, _ = plot_bag.load(str(teleport_bag(tmp_path / 't.bag')))
    assert plot_bag.segments(tracks['turtle1']) == [(0, 30), (30, 230)]
    assert plot_bag.start_index(tracks['turtle1']) == 30
    assert plot_bag.segments(tracks['turtle2']) == [(0, 100), (100, 230)]
    assert plot_bag.start_index(tracks['turtle2']) == 0
    assert plot_bag.segments(tracks['turtle3']) == [(0, 50)]


def test_spawner_move_shorter_than_the_margin_is_still_a_teleport(tmp_path):
    c = plot_bag.CENTER
    _, tracks, _ = plot_bag.load(str(teleport_bag(tmp_path / 't.bag', spawn_move=(c + 0.05, c, 0.3))))
    assert plot_bag.segments(tracks['turtle1']) == [(0, 30), (30, 230)]
    assert plot_bag.start_index(tracks['turtle1']) == 30


def test_segments_of_a_simulator_restart(tmp_path):
    _, tracks, _ = plot_bag.load(str(restart_bag(tmp_path / 'r.bag')))
    assert plot_bag.segments(tracks['turtle1']) == [(0, 100), (100, 120), (120, 170)]
    assert plot_bag.start_index(tracks['turtle1']) == 0


def _labels(fig):
    ax = fig.axes[0]
    renderer = fig.canvas.get_renderer()
    return ([t for t in ax.texts if t.get_text().startswith('step ')], renderer,
            ax.get_window_extent(renderer))


def test_step_labels_of_formations_ending_together_do_not_overlap(tmp_path):
    """Steps 1, 2 and 3 end in (almost) the same square, as series 2's steps 4 and 6 do."""
    tracks = {}
    for i, (start, corner) in enumerate(zip(STARTS, SQUARE)):
        tracks['turtle%d' % i] = [(k * DT, start[0] + (corner[0] - start[0]) * min(k / 300, 1),
                                   start[1] + (corner[1] - start[1]) * min(k / 300, 1), 0.0, 0.5)
                                  for k in range(600)]
    events = [(t, dict(series=2, step=s, kind='done', what='square', detail='shape error 0.0100 m'))
              for s, t in ((1, 5.0), (2, 6.0), (3, 7.0))]
    bag = write_bag(tmp_path / 'l.bag', tracks, events)
    fig = plot_bag.figure(str(bag))
    try:
        fig.canvas.draw()
        texts, renderer, axes_box = _labels(fig)
        boxes = [t.get_window_extent(renderer) for t in texts]
    finally:
        plt.close(fig)
    assert sorted(t.get_text() for t in texts) == ['step 1', 'step 2', 'step 3']
    for i in range(len(boxes)):
        assert axes_box.contains(boxes[i].x0, boxes[i].y0) and axes_box.contains(boxes[i].x1, boxes[i].y1)
        for j in range(i):
            assert not boxes[i].overlaps(boxes[j]), (texts[i].get_text(), texts[j].get_text())
