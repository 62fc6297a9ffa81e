#!/usr/bin/env python3
"""Plot one recorded formation-stabilization test series from a rosbag.

Usage:
    rosrun rosbag_tests plot_bag BAG OUT.png [--title TEXT]

Draws the turtlesim world square, each turtle's path (from /<name>/pose),
its start (hollow circle) and end (filled marker + heading arrow), and, for
every "done" event on /scenario/events, the formation outline through the
turtles' positions at that moment, labelled with its step number (labels are
placed so that they do not cover each other).  The default title is the
bag's file name plus the scenario summary (ok / FAIL) when the bag has one.

A teleport is not drawn as a path: a move between two pose samples larger
than the simulator can drive in that time (the fastest of the controller's
default speed limit and the turtle's recorded linear_velocity, times the
time between the samples, one simulator step at least, plus JUMP_MARGIN),
or any move off or onto turtlesim's default pose longer than one step can
drive (spawn_agents teleporting turtlesim's own turtle1 to its spawn pose; a
restarted simulator's new turtle1), starts a new path segment.  The start
marker is where the robot started after that move of the spawner.

Reads the bag file directly with the rosbag API, so no ROS master is needed.
Also importable: plot(bag_path, out_png, title=None), or figure(bag_path,
title=None) for the matplotlib figure itself.
"""
import argparse
import os
import re
import sys

import matplotlib
matplotlib.use('Agg')  # headless: runs on CI / over ssh without a display
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import rosbag  # noqa: E402
import genpy  # noqa: E402
import yaml  # noqa: E402
from first_turn_then_move.control import DEFAULTS as CONTROL_DEFAULTS  # noqa: E402
from headless_turtlesim.kinematics import CENTER, DT, WORLD  # noqa: E402
from rosbag_tests.bags import EVENTS_TOPIC, event_dict  # noqa: E402

POSE_TYPE = 'turtlesim/Pose'
POSE_RE = re.compile(r'^/([^/]+)/pose$')
MAX_PATH_POINTS = 2000  # far more than a figure can resolve; keeps plotting fast
FIGSIZE, DPI = (13.0, 8.0), 100  # the square world and, beside it, a legend of step names
# A turtle moves at most this fast unless its recorded linear_velocity says more (the
# scenario's ~drive_speed, a controller given another ~max_linear).
MAX_SPEED = CONTROL_DEFAULTS['max_linear']
# Added to the distance a turtle can drive between two samples before a move counts as a
# teleport: 12 simulator steps at MAX_SPEED, far above the float32 rounding, the receive-time
# jitter and a dropped sample or two of a recording, far below any teleport worth showing.
JUMP_MARGIN = 0.1
# Where turtlesim (and headless_turtlesim) put their own turtle1 before spawn_agents moves it.
DEFAULT_POSE = (CENTER, CENTER, 0.0)
DEFAULT_POSE_TOL = 1e-4     # float32 rounding of the published pose
KNOWN_MOVE_TOL = 1e-3       # m: float32 rounding of a step's length


class BagError(Exception):
    """Bad input; reported as a one-line message rather than a traceback."""


def natural_key(name):
    """Sort key so that turtle2 comes before turtle10."""
    return [int(p) if p.isdigit() else p for p in re.split(r'(\d+)', name)]


def load(bag_path):
    """Return (agents, tracks, events); tracks[name] is an (N, 5) array t, x, y, theta,
    linear_velocity."""
    if not os.path.isfile(bag_path):
        raise BagError('no such bag file: %s' % bag_path)
    try:
        with rosbag.Bag(bag_path) as bag:
            topics = bag.get_type_and_topic_info().topics
            pose_topics = {t: POSE_RE.match(t).group(1) for t, info in topics.items()
                           if POSE_RE.match(t) and info.msg_type == POSE_TYPE}
            if not pose_topics:
                raise BagError('no %s topics matching /<name>/pose in %s' % (POSE_TYPE, bag_path))
            rows = {name: [] for name in pose_topics.values()}
            events = []
            # Bag receive times (not the event's stamp) put poses and events on one clock,
            # whatever epoch the scenario node used for its own "t" field.
            for topic, msg, stamp in bag.read_messages(topics=list(pose_topics) + [EVENTS_TOPIC]):
                if topic == EVENTS_TOPIC:
                    try:
                        events.append((stamp.to_sec(), event_dict(msg)))
                    except (AttributeError, ValueError, yaml.YAMLError):
                        continue  # a malformed event should not cost the whole figure
                else:
                    rows[pose_topics[topic]].append((stamp.to_sec(), msg.x, msg.y, msg.theta,
                                                     msg.linear_velocity))
    except rosbag.ROSBagUnindexedException:
        # Typical of a recorder killed mid-write; the fix is known, so name it.
        raise BagError('cannot read bag %s: unindexed (run: rosbag reindex)' % bag_path)
    except (rosbag.ROSBagException, genpy.DeserializationError, OSError) as e:
        raise BagError('cannot read bag %s: %s' % (bag_path, e))
    agents = sorted((n for n in rows if rows[n]), key=natural_key)
    if not agents:
        raise BagError('pose topics in %s hold no messages' % bag_path)
    return agents, {n: np.asarray(rows[n], dtype=float) for n in agents}, events


def position_at(track, t):
    """Position at time t, interpolated (clamped to the recorded range)."""
    return np.interp(t, track[:, 0], track[:, 1]), np.interp(t, track[:, 0], track[:, 2])


def at_default_pose(track):
    """Per sample: True where the turtle is exactly at turtlesim's default pose."""
    return ((np.abs(track[:, 1] - DEFAULT_POSE[0]) < DEFAULT_POSE_TOL)
            & (np.abs(track[:, 2] - DEFAULT_POSE[1]) < DEFAULT_POSE_TOL)
            & (np.abs(track[:, 3] - DEFAULT_POSE[2]) < DEFAULT_POSE_TOL))


def teleports(track):
    """Per step i (sample i to sample i + 1): True where the turtle was teleported, not driven.

    A move is a teleport when it is longer than the turtle can drive in the time between the two
    samples (one simulator step at least, as two samples can be stamped alike) plus JUMP_MARGIN,
    or when it leaves or reaches turtlesim's default pose and is longer than one simulator step
    can drive, whatever the time between the samples: spawn_agents moving turtlesim's own turtle1
    to where it belongs, however close that is, and a restarted simulator putting turtle1 back
    at its default pose, however long it was gone.
    """
    if len(track) < 2:
        return np.zeros(0, dtype=bool)
    speed = max(MAX_SPEED, float(np.max(np.abs(track[:, 4]))))
    dist = np.hypot(np.diff(track[:, 1]), np.diff(track[:, 2]))
    reach = speed * np.maximum(np.diff(track[:, 0]), DT)
    default = at_default_pose(track)
    known = (default[:-1] | default[1:]) & (dist > speed * DT + KNOWN_MOVE_TOL)
    return (dist > reach + JUMP_MARGIN) | known


def segments(track):
    """The track split at its teleports: a list of (start, stop) sample index ranges."""
    cuts = [0] + [int(i) + 1 for i in np.flatnonzero(teleports(track))] + [len(track)]
    return list(zip(cuts[:-1], cuts[1:]))


def start_index(track):
    """Index of the sample where the robot started: the first one after the spawner moved it off
    turtlesim's default pose (0 when it never was there)."""
    for start, stop in segments(track):
        if not at_default_pose(track[start:stop]).all():
            return start
    return 0


def default_title(bag_path, events):
    title = os.path.basename(bag_path)
    summaries = [ev for _, ev in events if ev.get('kind') == 'summary' and 'ok' in ev]
    if summaries:
        title += ' \u2014 ' + ('ok' if summaries[-1]['ok'] else 'FAIL')
    return title


def figure(bag_path, title=None):
    """The bag drawn as a matplotlib figure (the caller closes it); raises BagError on unusable
    input."""
    agents, tracks, events = load(bag_path)
    fig, ax = plt.subplots(figsize=FIGSIZE, dpi=DPI)
    try:
        outlines = _draw(ax, agents, tracks, events)
        ax.set_title(title if title is not None else default_title(bag_path, events))
        # Legend outside the square so it never hides a path; keep the pixel size fixed.
        ax.legend(loc='upper left', bbox_to_anchor=(1.02, 1.0), fontsize='small',
                  borderaxespad=0.0)
        fig.subplots_adjust(left=0.07, right=0.70, top=0.93, bottom=0.08)
        fig.canvas.draw()   # lays the axes out: the labels are placed in pixels
        place_step_labels(ax, outlines)
    except BaseException:
        plt.close(fig)
        raise
    return fig


def plot(bag_path, out_png, title=None):
    """Render the bag to out_png; raises BagError on unusable input."""
    fig = figure(bag_path, title)
    try:
        fig.savefig(out_png, dpi=DPI)
    finally:
        plt.close(fig)  # plot() may be called in a loop; don't leak figures
    return out_png


# Where a step label may sit around an outline's vertex: offset in points, alignment.
LABEL_SPOTS = [((4, 4), 'left', 'bottom'), ((-4, 4), 'right', 'bottom'),
               ((4, -4), 'left', 'top'), ((-4, -4), 'right', 'top')]


def _overlap(a, b):
    """Area in pixels^2 shared by two Bboxes."""
    w = min(a.x1, b.x1) - max(a.x0, b.x0)
    h = min(a.y1, b.y1) - max(a.y0, b.y0)
    return max(w, 0.0) * max(h, 0.0)


def place_step_labels(ax, outlines):
    """Writes each outline's label ("step N") at one of its vertices, the highest first, on the
    first spot where it covers no label placed before it and stays inside the axes; when no
    spot is free, on the one it covers least. ``outlines``: (text, vertices (k, 2), colour).
    Returns the Text artists. Needs the figure laid out (canvas drawn) to measure the text."""
    renderer = ax.figure.canvas.get_renderer()
    inside = ax.get_window_extent(renderer)
    placed, texts = [], []
    for text, pts, col in outlines:
        best = None
        for xy in pts[np.argsort(-pts[:, 1], kind='stable')]:
            for offset, ha, va in LABEL_SPOTS:
                ann = ax.annotate(text, xy=tuple(xy), xytext=offset, textcoords='offset points',
                                  ha=ha, va=va, color=col, fontsize='small')
                box = ann.get_window_extent(renderer).padded(1.0)  # 1 px apart at least
                out = box.width * box.height - _overlap(box, inside)
                cost = sum(_overlap(box, other) for other in placed) + out
                if best is None or cost < best[0]:
                    if best is not None:
                        best[1].remove()
                    best = (cost, ann, box)
                else:
                    ann.remove()
                if cost == 0:
                    break
            if best[0] == 0:
                break
        placed.append(best[2])
        texts.append(best[1])
    return texts


def _path(track, step):
    """x, y of the track thinned to every ``step``-th sample, each segment keeping its end points,
    with NaN between segments so that no line is drawn across a teleport."""
    parts = []
    for start, stop in segments(track):
        seg = track[start:stop]
        parts.append(np.vstack([seg[::step], seg[-1:]])[:, 1:3])
        parts.append(np.full((1, 2), np.nan))
    return np.vstack(parts[:-1])


def _draw(ax, agents, tracks, events):
    """Draws the world, the paths and the formation outlines; returns the outlines to label, as
    (text, vertices, colour)."""
    ax.add_patch(plt.Rectangle((0, 0), WORLD, WORLD, fill=False, color='0.3', lw=1.2))
    margin = 0.3
    ax.set_xlim(-margin, WORLD + margin)
    ax.set_ylim(-margin, WORLD + margin)
    ax.set_aspect('equal')
    ax.grid(True, color='0.9', lw=0.6)
    ax.set_axisbelow(True)
    ax.set_xlabel('x [m]')
    ax.set_ylabel('y [m]')

    cmap = plt.get_cmap('tab10' if len(agents) <= 10 else 'turbo')
    colours = [cmap(i if len(agents) <= 10 else i / max(len(agents) - 1, 1))
               for i in range(len(agents))]
    arrow_len = 0.04 * WORLD
    for name, col in zip(agents, colours):
        tr = tracks[name]
        path = _path(tr, max(1, len(tr) // MAX_PATH_POINTS))
        ax.plot(path[:, 0], path[:, 1], '-', color=col, lw=1.4, label=name)
        first = tr[start_index(tr)]
        ax.plot(first[1], first[2], 'o', mfc='none', mec=col, ms=9, mew=1.5)
        x, y, th = tr[-1, 1], tr[-1, 2], tr[-1, 3]
        ax.plot(x, y, 'o', color=col, ms=7)
        ax.annotate('', xy=(x + arrow_len * np.cos(th), y + arrow_len * np.sin(th)),
                    xytext=(x, y), arrowprops=dict(arrowstyle='->', color=col, lw=1.5))
    # Proxy artists: one legend entry per marker meaning instead of one per turtle.
    ax.plot([], [], 'o', mfc='none', mec='0.2', label='start')
    ax.plot([], [], 'o', color='0.2', label='end (arrow: heading)')

    done = [(t, ev) for t, ev in events if ev.get('kind') == 'done']
    # Steps that waited for a formation carry its shape error: outline only those when present,
    # the others (service calls) would repeat the same polygon.
    if any('shape_error' in ev for _, ev in done):
        done = [(t, ev) for t, ev in done if 'shape_error' in ev]
    ev_cmap = plt.get_cmap('Dark2')
    outlines = []
    for i, (t, ev) in enumerate(done):
        pts = np.array([position_at(tracks[n], t) for n in agents])
        closed = np.vstack([pts, pts[:1]])
        step_no = ev.get('step', i + 1)
        col = ev_cmap(i % 8)
        label = 'step %s: %s' % (step_no, ev.get('what', 'done'))
        ax.plot(closed[:, 0], closed[:, 1], '--', color=col, lw=1.2, label=label)
        outlines.append(('step %s' % step_no, pts, col))
    return outlines


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('bag', help='input .bag file')
    ap.add_argument('out', help='output .png file')
    ap.add_argument('--title', default=None, help='figure title (default: bag name + summary)')
    args = ap.parse_args(argv)
    try:
        plot(args.bag, args.out, args.title)
    except BagError as e:
        # Exception texts from rosbag can span lines; the contract is one line.
        print('plot_bag: error: %s' % ' '.join(str(e).split()), file=sys.stderr)
        return 1
    except OSError as e:  # e.g. unwritable output path
        print('plot_bag: error: cannot write %s: %s' % (args.out, e), file=sys.stderr)
        return 1
    print(args.out)
    return 0


if __name__ == '__main__':
    sys.exit(main())
