"""What each recorded series must show: the report's claims, checked on a SeriesBag. ROS-free
apart from the bag reading in rosbag_tests.bags."""
import numpy as np

from formation_stabilization import algorithm
from formation_testbed.series import SERIES
from headless_turtlesim.kinematics import WORLD


def expected_final(bag):
    """(formation, theta) the series must end in (formation_testbed.series.SERIES)."""
    series = SERIES[bag.summary()['series']]
    return series.final, series.final_theta(float(bag.params.get('theta', 0.0)))


def check(bag):
    """Returns a list of failures (empty when the bag shows what the series claims)."""
    fails = []
    summary = bag.summary()
    if summary is None:
        return ['no summary event: the recording is incomplete']
    if not summary.get('ok'):
        fails.append('the series failed: %s' % summary.get('what'))
    tol = float(bag.params.get('reached_tolerance', 0.1))
    name, theta = expected_final(bag)
    z = np.array(bag.params['formations'][name], float)
    err = algorithm.shape_error(bag.final_positions(), z, algorithm.rotation_2d(theta))
    if err >= tol:
        fails.append('final poses are not the %s (theta %.3f): shape error %.3f m' % (name, theta, err))
    for agent in bag.agents:
        rows = bag.poses[agent]
        if not rows:
            fails.append('no %s/pose in the bag' % agent)
            continue
        # the simulator publishes every 16 ms step in lockstep: a complete recording has them all
        expected = round((rows[-1][0] - rows[0][0]) / 0.016) + 1
        if len(rows) < 0.99 * expected:
            fails.append('%s/pose: %d messages recorded, %d steps simulated' % (agent, len(rows), expected))
        xy = np.array([r[1:3] for r in rows])
        if not ((xy > 0) & (xy < WORLD)).all():
            fails.append('%s touched a wall' % agent)
    if summary['series'] == 2:
        fails += _check_drive_away(bag, tol)
    return fails


def _check_drive_away(bag, tol):
    """While one turtle was driven away and parked, the other three formed the square around it."""
    done = bag.done()
    first = done[0]
    kept = [e for e in done if e['what'].startswith('square kept around')]
    drove = [e for e in done if e['what'].startswith('drove ')]
    if not kept or not drove:
        return ['series 2 has no drive-away steps']
    agent = drove[0]['agent']
    i = bag.agents.index(agent)
    z = np.array(bag.params['formations']['square'], float)
    r = algorithm.rotation_2d(float(bag.params.get('theta', 0.0)))
    before, after = bag.positions_at(first['t']), bag.positions_at(kept[0]['t'])
    fails = []
    moved = float(np.hypot(*(after[i] - before[i])))
    if moved < 1.0:
        fails.append('%s was moved only %.2f m' % (agent, moved))
    err = algorithm.shape_error(after, z, r)
    if err >= tol:
        fails.append('the others did not form the square around %s: shape error %.3f m' % (agent, err))
    # a translation: the square's slots relative to the driven turtle are the same as before
    rel_before = np.delete(before - before[i], i, axis=0)
    rel_after = np.delete(after - after[i], i, axis=0)
    if np.abs(rel_after - rel_before).max() >= 3 * tol:
        fails.append('the formation around %s is not the former one translated (%.3f m off)'
                     % (agent, np.abs(rel_after - rel_before).max()))
    return fails
