"""Unit tests of the ROS-free marker geometry (formation_stabilization.markers)."""
import math

import numpy as np
import pytest
import scipy.sparse as sp    # python3-scipy is a dependency (package.xml): missing is a failure, not a skip
from hypothesis import given, settings, strategies as st

from formation_stabilization import algorithm as alg
from formation_stabilization import markers as mk
from headless_turtlesim.kinematics import WORLD as W

THIRD = 1.0 / 3.0
A4 = np.full((4, 4), THIRD) - THIRD * np.eye(4)
SQUARE = np.array([[0, 0], [0, 3], [3, 3], [3, 0]], float)
AGENTS = ['turtle0', 'turtle1', 'turtle2', 'turtle3']
WORLD = (0.0, 0.0, W, W)

coords = st.floats(0.5, 10.5, allow_nan=False)


def poses_of(xy):
    return np.column_stack([np.asarray(xy, float), np.zeros(len(xy))])


@settings(max_examples=60, deadline=None)
@given(st.lists(st.tuples(coords, coords), min_size=4, max_size=4), st.floats(-math.pi, math.pi))
def test_on_the_reports_balanced_graph_the_slots_are_where_equation_1_settles(start, theta):
    """The complete graph with equal weights keeps the centroid, so iterating equation (1) from
    the agents' positions ends exactly at the slots drawn."""
    p = np.array(start)
    r = alg.rotation_2d(theta)
    settled, steps = alg.iterate(p, A4, SQUARE, 0.25, r, tol=1e-10)
    assert steps is not None
    assert np.allclose(mk.settled_slots(p, SQUARE, theta), settled, atol=1e-8)


def test_the_slots_are_the_rotated_shape_around_the_centroid():
    p = np.array([[1.0, 1.0], [2.0, 5.0], [6.0, 4.0], [5.0, 2.0]])
    s = mk.settled_slots(p, SQUARE, math.pi / 2)
    assert np.allclose(s.mean(axis=0), p.mean(axis=0))
    # rotated 90 degrees counter-clockwise: (0, 3) - centre (1.5, 1.5) = (-1.5, 1.5) -> (-1.5, -1.5)
    assert np.allclose(s[1] - s.mean(axis=0), [-1.5, -1.5])
    assert np.allclose(s[3] - s.mean(axis=0), [1.5, 1.5])


def test_an_unbalanced_graph_does_not_keep_the_centroid_and_the_slots_say_where_agents_are_now():
    """eight.yaml's kind of graph (agent 1 anchored on agent 0 only): equation (1) settles around
    the anchors, not the start's centroid; the drawn slots are the fit to the current positions."""
    a = np.array([[0, 1, 0], [1, 0, 0], [1, 0, 0]], float)
    z = np.array([[0, 0], [1, 0], [0, 1]], float)
    p = np.array([[0.0, 0.0], [1.0, 0.0], [9.0, 9.0]])
    settled, _ = alg.iterate(p, a, z, 0.5, tol=1e-10)
    assert not np.allclose(settled.mean(axis=0), p.mean(axis=0), atol=0.1)
    assert np.allclose(mk.settled_slots(p, z, 0.0).mean(axis=0), p.mean(axis=0))


def test_absent_agents_have_no_slot_and_the_rest_fit_their_own_centroid():
    p = np.array([[1.0, 1.0], [2.0, 5.0], [6.0, 4.0], [50.0, 50.0]])
    present = [True, True, True, False]
    s = mk.settled_slots(p, SQUARE, 0.0, present)
    assert np.isnan(s[3]).all()
    assert np.allclose(s[:3].mean(axis=0), p[:3].mean(axis=0))
    assert np.allclose(s[1] - s[0], SQUARE[1] - SQUARE[0])
    assert np.isnan(mk.settled_slots(p, SQUARE, 0.0, [False] * 4)).all()


def test_graph_edges_of_the_complete_graph_are_six_lines():
    edges = mk.graph_edges(A4)
    assert sorted(edges) == [(i, j, False) for i in range(4) for j in range(i + 1, 4)]


def test_graph_edges_of_a_digraph_are_arrows_from_the_sensing_agent():
    a = np.zeros((4, 4))
    a[0, 1] = a[1, 0] = 1.0      # a pair that senses both ways: one line
    a[2, 0] = a[3, 2] = 0.5      # one-way: agent 2 senses 0, agent 3 senses 2
    assert sorted(mk.graph_edges(a)) == [(0, 1, False), (2, 0, True), (3, 2, True)]


def test_graph_edges_take_a_sparse_matrix():
    a = np.zeros((3, 3))
    a[1, 0] = a[2, 1] = 1.0
    assert sorted(mk.graph_edges(sp.csr_matrix(a))) == [(1, 0, True), (2, 1, True)]


def _build(present=(True,) * 4, goals=None, safety=0.0, edges=None, xy=None):
    xy = [[1.0, 1.0], [2.0, 5.0], [6.0, 4.0], [5.0, 2.0]] if xy is None else xy
    goals = np.array([[1.5, 1.5], [2.0, 4.0], [5.0, 4.0], [4.5, 2.5]]) if goals is None else goals
    return mk.build(AGENTS, poses_of(xy), present, SQUARE, 0.0, goals,
                    mk.graph_edges(A4) if edges is None else edges, WORLD, safety)


def keys(shapes, ns=None):
    return sorted(s.key for s in shapes if ns is None or s.ns == ns)


def test_build_draws_every_namespace_with_stable_ids():
    shapes = _build(safety=0.25)
    assert len(set(keys(shapes))) == len(shapes), 'two markers share a key'
    per_agent = [0, 1, 2, 3]
    for ns in ('slots', 'goals', 'safety', 'robots', 'names'):
        assert [i for _, i in keys(shapes, ns)] == per_agent, ns
    assert keys(shapes, 'walls') == [('walls', 0)]
    assert keys(shapes, 'formation') == [('formation', 0)]
    assert [i for _, i in keys(shapes, 'edges')] == [1, 2, 3, 6, 7, 11]   # i * 4 + j, i < j
    assert [s.text for s in shapes if s.ns == 'names'] == AGENTS
    assert set(mk.NAMESPACES) == {s.ns for s in shapes}


def test_the_shapes_are_where_the_state_says():
    shapes = {s.key: s for s in _build(safety=0.25)}
    walls = shapes[('walls', 0)].points
    assert walls[0] == walls[-1] and {(x, y) for x, y, _ in walls} == {
        (0.0, 0.0), (W, 0.0), (W, W), (0.0, W)}
    slots = mk.settled_slots(np.array([[1.0, 1.0], [2.0, 5.0], [6.0, 4.0], [5.0, 2.0]]), SQUARE, 0.0)
    for i in range(4):
        assert shapes[('slots', i)].position[:2] == pytest.approx(tuple(slots[i]))
    assert shapes[('goals', 2)].position[:2] == (5.0, 4.0)
    assert shapes[('safety', 1)].position[:2] == (2.0, 5.0)
    assert shapes[('safety', 1)].scale[:2] == (0.5, 0.5)          # radius 0.25
    outline = shapes[('formation', 0)].points
    assert len(outline) == 5 and outline[0] == outline[-1]
    # the edge 0 - 2 runs between the two robots, ROBOT_RADIUS short of each centre
    (ax, ay, _), (bx, by, _) = shapes[('edges', 2)].points
    assert math.hypot(ax - 1.0, ay - 1.0) == pytest.approx(mk.ROBOT_RADIUS)
    assert math.hypot(bx - 6.0, by - 4.0) == pytest.approx(mk.ROBOT_RADIUS)
    assert shapes[('edges', 2)].kind == mk.LINE_STRIP


def test_a_one_way_edge_is_an_arrow_toward_the_sensed_agent():
    shapes = {s.key: s for s in _build(edges=[(2, 0, True)])}
    arrow = shapes[('edges', 2 * 4 + 0)]
    assert arrow.kind == mk.ARROW
    (ax, ay, _), (bx, by, _) = arrow.points
    assert math.hypot(ax - 6.0, ay - 4.0) < math.hypot(bx - 6.0, by - 4.0)   # starts at agent 2
    assert math.hypot(bx - 1.0, by - 1.0) == pytest.approx(mk.ROBOT_RADIUS)  # points at agent 0


def test_an_absent_agent_has_no_marker_and_no_edge():
    shapes = _build(present=(True, True, False, True), safety=0.25)
    assert all(s.id != 2 for s in shapes if s.ns in ('slots', 'goals', 'safety', 'robots', 'names'))
    assert [i for _, i in keys(shapes, 'edges')] == [1, 3, 7]          # 0-1, 0-3, 1-3
    outline = next(s for s in shapes if s.ns == 'formation').points
    assert len(outline) == 4                                          # 3 slots, closed


def test_no_goal_no_goal_marker_and_no_radius_no_circles():
    goals = np.full((4, 2), np.nan)
    goals[0] = (1.0, 2.0)
    shapes = _build(goals=goals)
    assert keys(shapes, 'goals') == [('goals', 0)]
    assert keys(shapes, 'safety') == []


def test_robots_close_together_have_no_edge_between_them():
    shapes = _build(xy=[[1.0, 1.0], [1.2, 1.1], [6.0, 4.0], [5.0, 2.0]])
    assert ('edges', 1) not in keys(shapes)


def test_no_agent_present_leaves_the_walls():
    assert keys(_build(present=(False,) * 4)) == [('walls', 0)]


def test_tracker_deletes_what_is_gone_and_everything_at_the_end():
    t = mk.Tracker()
    assert t.update(_build()) == []
    gone = t.update(_build(present=(True, True, True, False)))
    assert ('slots', 3) in gone and ('names', 3) in gone and ('edges', 3) in gone
    assert ('slots', 2) not in gone
    assert t.update(_build()) == []                       # back: drawn again, nothing to delete
    everything = t.clear()
    assert ('walls', 0) in everything and len(everything) == len(_build())
    assert t.update([]) == []
