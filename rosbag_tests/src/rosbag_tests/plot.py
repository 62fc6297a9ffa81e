#!/usr/bin/env python3
"""Plot one recorded formation-stabilization test series from a rosbag.

Usage:
    rosrun rosbag_tests plot_bag BAG OUT.png [--title TEXT]

Draws the turtlesim world square, each turtle's path (from /<name>/pose),
its start (hollow circle) and end (filled marker + heading arrow), and, for
every "done" event on /scenario/events, the formation outline through the
turtles' positions at that moment.  The default title is the bag's file
name plus the scenario summary (ok / FAIL) when the bag has one.

Reads the bag file directly with the rosbag API, so no ROS master is needed.
Also importable: plot(bag_path, out_png, title=None).
"""
import argparse
import json
import os
import re
import sys

import matplotlib
matplotlib.use('Agg')  # headless: runs on CI / over ssh without a display
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import rosbag  # noqa: E402
import genpy  # noqa: E402

WORLD = 11.088889  # turtlesim's world edge length in metres
POSE_TYPE = 'turtlesim/Pose'
EVENTS_TOPIC = '/scenario/events'
POSE_RE = re.compile(r'^/([^/]+)/pose$')
MAX_PATH_POINTS = 2000  # far more than a figure can resolve; keeps plotting fast
FIGSIZE, DPI = (13.0, 8.0), 100  # the square world and, beside it, a legend of step names


class BagError(Exception):
    """Bad input; reported as a one-line message rather than a traceback."""


def natural_key(name):
    """Sort key so that turtle2 comes before turtle10."""
    return [int(p) if p.isdigit() else p for p in re.split(r'(\d+)', name)]


def load(bag_path):
    """Return (agents, tracks, events); tracks[name] is an (N, 4) array t, x, y, theta."""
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
            # Bag receive times (not the JSON "t") put poses and events on one clock,
            # whatever epoch the scenario node used for its own "t" field.
            for topic, msg, stamp in bag.read_messages(topics=list(pose_topics) + [EVENTS_TOPIC]):
                if topic == EVENTS_TOPIC:
                    try:
                        ev = json.loads(msg.data)
                    except (ValueError, AttributeError):
                        continue  # a malformed event should not cost the whole figure
                    if isinstance(ev, dict):
                        events.append((stamp.to_sec(), ev))
                else:
                    rows[pose_topics[topic]].append((stamp.to_sec(), msg.x, msg.y, msg.theta))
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


def default_title(bag_path, events):
    title = os.path.basename(bag_path)
    summaries = [ev for _, ev in events if ev.get('kind') == 'summary' and 'ok' in ev]
    if summaries:
        title += ' \u2014 ' + ('ok' if summaries[-1]['ok'] else 'FAIL')
    return title


def plot(bag_path, out_png, title=None):
    """Render the bag to out_png; raises BagError on unusable input."""
    agents, tracks, events = load(bag_path)
    fig, ax = plt.subplots(figsize=FIGSIZE, dpi=DPI)
    try:
        _draw(ax, agents, tracks, events)
        ax.set_title(title if title is not None else default_title(bag_path, events))
        # Legend outside the square so it never hides a path; keep the pixel size fixed.
        ax.legend(loc='upper left', bbox_to_anchor=(1.02, 1.0), fontsize='small',
                  borderaxespad=0.0)
        fig.subplots_adjust(left=0.07, right=0.70, top=0.93, bottom=0.08)
        fig.savefig(out_png, dpi=DPI)
    finally:
        plt.close(fig)  # plot() may be called in a loop; don't leak figures
    return out_png


def _draw(ax, agents, tracks, events):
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
        step = max(1, len(tr) // MAX_PATH_POINTS)
        path = np.vstack([tr[::step], tr[-1:]])  # keep the true end point
        ax.plot(path[:, 1], path[:, 2], '-', color=col, lw=1.4, label=name)
        ax.plot(tr[0, 1], tr[0, 2], 'o', mfc='none', mec=col, ms=9, mew=1.5)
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
    for i, (t, ev) in enumerate(done):
        pts = np.array([position_at(tracks[n], t) for n in agents])
        closed = np.vstack([pts, pts[:1]])
        step_no = ev.get('step', i + 1)
        col = ev_cmap(i % 8)
        label = 'step %s: %s' % (step_no, ev.get('what', 'done'))
        ax.plot(closed[:, 0], closed[:, 1], '--', color=col, lw=1.2, label=label)
        top = pts[np.argmax(pts[:, 1])]
        ax.annotate('step %s' % step_no, xy=top, xytext=(4, 4),
                    textcoords='offset points', color=col, fontsize='small')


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
