"""The safety filter in the ROS-free model of the whole closed loop (formation_testbed.closed_loop):
the deadlock rules hold the formation's runs, not only single steps."""
import numpy as np
import pytest

from formation_safety import DEFAULTS, SafetyFilter
from formation_safety.decentralized import RobotTeam
from formation_testbed import closed_loop
from formation_testbed.closed_loop import ARENA
from formation_testbed.placement import spawn_poses

# the report's graph and line (formation_bringup/config/default.yaml)
REPORT_A = (np.ones((4, 4)) - np.eye(4)) / 3
REPORT_LINE = [[0, 0], [1, 1], [2, 2], [3, 3]]


def test_turn_first_livelock_is_broken():
    # series 3, seed 15 (bench/safety.py), in the ROS-free closed loop: two of the four turtles
    # end up facing each other at the barrier with their goals behind each other; with the
    # turn-first controller, the right bias alone turned each robot away exactly as fast as its
    # controller turned it back, and the line was never reached. Turning in place toward a
    # neighbour now counts as approaching it.
    start = np.array(spawn_poses(4, 15))
    r = closed_loop.run(start, REPORT_A, [(REPORT_LINE, 0.0)],
                        safety=SafetyFilter(ARENA), step_timeout=60.0)
    assert r['reached'], r
    assert r['closest'] >= DEFAULTS['safety_distance']


# Starts with one pair 0.6-0.9 m apart (turtle2, turtle3), the report's graph, to the line:
# without the escape each of these froze with that pair 0.61 m apart, both turning in place
# toward a heading inside the barrier until the right bias cancelled the turn (series 3 seed 3
# did the same live, under load, after a 2 s pose stall).
HELD_STARTS = {
    3: [[2.185, 2.253, 1.474], [3.394, 4.965, -2.427], [7.91, 5.332, -0.683], [8.534, 5.711, 0.105]],
    9: [[8.462, 7.229, -2.975], [3.795, 8.823, -0.394], [6.325, 8.383, -0.095], [6.033, 8.909, -2.732]],
    42: [[7.692, 2.253, -2.337], [5.011, 9.305, -0.312], [8.369, 7.589, -0.812], [8.019, 8.301, 2.681]],
}


def _to_the_line(start, **params):
    return closed_loop.run(np.array(start), REPORT_A, [(REPORT_LINE, 0.0)], safety=SafetyFilter(ARENA, **params), step_timeout=60.0)


@pytest.mark.parametrize('seed', sorted(HELD_STARTS))
def test_held_pair_backs_away_and_the_line_is_reached(seed):
    r = _to_the_line(HELD_STARTS[seed])
    assert r['reached'], r
    assert r['closest'] >= DEFAULTS['safety_distance'], r
    assert r['blocked'] == [], r                  # nobody held still for 5 s


def test_without_the_escape_the_pair_stays_held():
    r = _to_the_line(HELD_STARTS[3], escape_after=0.0)
    assert not r['reached']
    assert {k for _, k in r['blocked']} == {2, 3}, r


# Series 3 on noisy, slow bases with the per-robot filter (bench/safety_turtlebot2.md of
# 2026-12-24 05:16: these seeds were not reached). 17: four turtles in a knot about 0.65 m
# apart, each held at about a tenth of its wanted speed with a noisy period let through now and
# then, which ended the escape's hold every time. 92: the line's end slot 0.08 m from a wall;
# the robot was held against it for ever (its goal clamped only to the wall itself). Burger seed
# 134: four turtles knotted the same way escaped again and again, 0.1 m each time at the Burger's
# 0.2 m/s in escape_time's old fixed 1 s, and met again (a livelock).
BASE_CAPS = {'turtlebot2': {'max_linear': 0.5, 'max_angular': 1.5},    # config/base/<profile>.yaml
             'turtlebot3': {'max_linear': 0.2, 'max_angular': 1.5}}


@pytest.mark.parametrize('base, seed', [('turtlebot2', 17), ('turtlebot2', 92), ('turtlebot3', 134)])
def test_series3_on_robot_bases_is_reached(base, seed):
    caps = BASE_CAPS[base]
    start = np.array(spawn_poses(4, seed))
    r = closed_loop.run(start, REPORT_A, [(REPORT_LINE, 0.0), (REPORT_LINE, np.pi / 2)],
                        safety=RobotTeam(ARENA, 4, **caps), base=base, seed=seed, control=caps)
    assert r['reached'], r
    assert r['closest'] >= DEFAULTS['safety_distance'], r


def test_a_formation_wider_than_turtlesims_world_is_reached_in_a_larger_one():
    # bench/safety.py's circle50 runs in a world twice turtlesim's: the walls, the goals' clamp and
    # the wall distance are that world's. A pair 17 m apart is beyond turtlesim's 11.09 m world.
    start = [[3.0, 11.0, 0.0], [19.0, 11.0, np.pi]]
    apart = [[0.0, 0.0], [17.0, 0.0]]
    a = [[0.0, 1.0], [1.0, 0.0]]
    world = 2 * ARENA[2]
    r = closed_loop.run(start, a, [(apart, 0.0)], world=world, step_timeout=30.0,
                        safety=RobotTeam((0.0, 0.0, world, world), 2))
    assert r['reached'], r
    assert 2.0 < r['wall'] < 3.0, r            # 2.5 m from a wall, in that world
    small = closed_loop.run(start, a, [(apart, 0.0)], step_timeout=10.0)
    assert not small['reached'] and small['wall'] == 0.0     # turtlesim's: clamped at its wall
