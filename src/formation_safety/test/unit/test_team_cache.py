"""TeamCache, the per-robot filters' shared view of /team_poses (no master needed: it is fed
messages directly)."""
import math

import numpy as np
import rospy
from formation_msgs.msg import TeamPoses
from geometry_msgs.msg import Pose2D

from formation_safety.robot_filter_node import TeamCache


def team(frame, rows):
    msg = TeamPoses()
    msg.header.frame_id = frame
    msg.names = [r[0] for r in rows]
    msg.poses = [Pose2D(x=r[1], y=r[2], theta=r[3]) for r in rows]
    msg.stamps = [rospy.Time.from_sec(r[4]) for r in rows]
    return msg


def test_others_are_every_robot_but_itself_with_ages_and_missing_ones_kept():
    cache = TeamCache(frame_id='world', subscribe=False)
    cache.on_team(team('world', [('a', 1.0, 2.0, 0.5, 10.0), ('b', 3.0, 4.0, -1.0, 10.0), ('c', 5.0, 6.0, 0.0, 9.0)]))
    got = cache.others('b', 10.5)
    assert isinstance(got, np.ndarray) and got.shape == (2, 4)
    np.testing.assert_allclose(got, [[1.0, 2.0, 0.5, 0.5], [5.0, 6.0, 0.0, 1.5]])
    # b moves, c is missing from the next message: c stays where it was, with its old stamp;
    # a new robot d joins; a non-finite pose of a is ignored (a keeps its last one)
    cache.on_team(team('world', [('a', math.nan, 2.0, 0.5, 11.0), ('b', 3.5, 4.0, -1.0, 11.0), ('d', 7.0, 8.0, 1.0, 11.0)]))
    np.testing.assert_allclose(cache.others('a', 12.0), [[3.5, 4.0, -1.0, 1.0], [5.0, 6.0, 0.0, 3.0], [7.0, 8.0, 1.0, 1.0]])
    # a robot the team does not have sees every one; ages are never negative (a clock behind)
    assert cache.others('zz', 0.0).shape == (4, 4) and (cache.others('zz', 0.0)[:, 3] == 0.0).all()


def test_a_reader_keeps_the_table_it_took():
    cache = TeamCache(subscribe=False)
    cache.on_team(team('world', [('a', 1.0, 1.0, 0.0, 1.0), ('b', 2.0, 2.0, 0.0, 1.0)]))
    before = cache.others('a', 1.0)
    cache.on_team(team('world', [('b', 9.0, 9.0, 0.0, 2.0)]))
    np.testing.assert_allclose(before, [[2.0, 2.0, 0.0, 0.0]])          # not changed under it
    np.testing.assert_allclose(cache.others('a', 2.0), [[9.0, 9.0, 0.0, 0.0]])


def test_a_message_in_another_frame_or_ragged_is_ignored():
    cache = TeamCache(frame_id='world', subscribe=False)
    cache.on_team(team('map', [('a', 1.0, 1.0, 0.0, 1.0)]))
    bad = team('world', [('a', 1.0, 1.0, 0.0, 1.0), ('b', 2.0, 2.0, 0.0, 1.0)])
    bad.stamps = bad.stamps[:1]
    cache.on_team(bad)
    assert cache.others('x', 1.0).shape == (0, 4) and cache.index == {}


def test_rows_are_in_the_order_of_the_names_whatever_order_the_robots_came_in():
    """Turtles spawned at once join the simulator in any order; the filter's sums over its
    neighbours must not depend on it (two runs of one seed parted by the last bit so)."""
    rows = {'t0': (1.0, 1.0, 0.0, 1.0), 't1': (2.0, 2.0, 0.0, 1.0), 't2': (3.0, 3.0, 0.0, 1.0), 't3': (4.0, 4.0, 0.0, 1.0)}
    seen = []
    for order in (['t1', 't0', 't3', 't2'], ['t3', 't2', 't1', 't0']):
        cache = TeamCache(subscribe=False)
        cache.on_team(team('world', [(order[0],) + rows[order[0]]]))             # one first, then the rest
        cache.on_team(team('world', [(n,) + rows[n] for n in order[1:]]))
        seen.append(cache.others('t1', 1.0))
    np.testing.assert_array_equal(seen[0], seen[1])
    np.testing.assert_array_equal(seen[0][:, 0], [1.0, 3.0, 4.0])
