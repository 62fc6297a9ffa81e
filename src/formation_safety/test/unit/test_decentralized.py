"""Unit tests of the per-robot safety filter (formation_safety.decentralized): each robot's own
share of every pair's barrier keeps every pair safe, stale neighbours and a stale own pose."""
import math

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from formation_safety import DEFAULTS, SafetyFilter, look_ahead_points, to_point_velocity
from formation_safety.decentralized import RobotFilter, default_range
from headless_turtlesim.kinematics import WORLD, unicycle_step

ARENA = (0.0, 0.0, WORLD, WORLD)   # a square arena of turtlesim's size
DT = 0.05


def step_team(filters, poses, wanted, t, ages=None):
    """Every robot filters its own wanted command seeing the others; returns the commands."""
    cmds = []
    for k, f in enumerate(filters):
        others = [tuple(p) + ((ages[j] if ages is not None else 0.0),)
                  for j, p in enumerate(poses) if j != k]
        cmds.append(f.filter(poses[k], wanted[k], others, now=t).cmd)
    return np.array(cmds)


def drive(filters, poses, goals, seconds, speed=0.5):
    """Each robot drives straight at its goal (a plain proportional nominal) through its own filter,
    on turtlesim's unicycle step; returns the poses' history."""
    poses = np.array(poses, float)
    history = [poses.copy()]
    for k in range(int(seconds / DT)):
        wanted = []
        for (x, y, th), (gx, gy) in zip(poses, goals):
            err = math.atan2(gy - y, gx - x) - th
            err = math.atan2(math.sin(err), math.cos(err))
            dist = math.hypot(gx - x, gy - y)
            wanted.append((min(speed, dist) * max(0.0, math.cos(err)), max(-1.5, min(1.5, 3.0 * err))))
        cmds = step_team(filters, poses, wanted, k * DT)
        for i in range(len(poses)):
            for _ in range(3):   # three turtlesim steps of the held command, about one period
                poses[i] = unicycle_step(*poses[i], cmds[i][0], cmds[i][1], DT / 3)
        history.append(poses.copy())
    return history


def closest(history):
    return min(SafetyFilter.closest_approach(p)[0] for p in history)


def test_each_robot_keeps_half_of_each_pair_row():
    f = RobotFilter(ARENA)
    pose = np.array([5.0, 5.0, 0.0])
    other = (5.0 + f.point_distance + 2 * f.look_ahead + 0.05, 5.0, math.pi, 0.0)
    r = f.filter(pose, (0.5, 0.0), [other], now=0.0)
    p = look_ahead_points(np.array([pose, other[:3]]), f.look_ahead)
    d = p[0] - p[1]
    h = d @ d - f.point_distance ** 2
    u = to_point_velocity([pose[2]], [r.cmd[0]], [r.cmd[1]], f.look_ahead)[0]
    assert -2 * d @ u <= 0.5 * f.gamma * h + 1e-6
    assert r.acted and r.solved and r.neighbours == 1


def test_a_stale_neighbour_is_inflated_and_taken_whole():
    f = RobotFilter(ARENA, bias=0.0)
    pose = (5.0, 5.0, 0.0)
    gap = f.point_distance + 2 * f.look_ahead + 0.3
    fresh = f.filter(pose, (0.5, 0.0), [(5.0 + gap, 5.0, math.pi, 0.0)]).cmd[0]
    stale = f.filter(pose, (0.5, 0.0), [(5.0 + gap, 5.0, math.pi, 2.0)]).cmd[0]
    assert stale < fresh
    # 2 s old: it could be 1 m closer; from 1.3 m away the robot may not drive at it at all
    assert stale <= 1e-6


def test_a_neighbour_beyond_the_range_does_not_count_unless_stale():
    f = RobotFilter(ARENA)
    far = (5.0 + f.range + 0.5, 5.0, math.pi)
    assert f.filter((5.0, 5.0, 0.0), (0.5, 0.0), [far + (0.0,)]).neighbours == 0
    assert f.filter((5.0, 5.0, 0.0), (0.5, 0.0), [far + (f.pose_timeout + 2.0,)]).neighbours == 1


def test_a_stale_own_pose_stops_the_robot():
    f = RobotFilter(ARENA)
    r = f.filter((5.0, 5.0, 0.0), (0.5, 0.3), [], pose_age=f.pose_timeout + 0.1)
    assert r.stopped and list(r.cmd) == [0.0, 0.0]
    assert f.filter((5.0, 5.0, 0.0), (0.5, 0.3), [], pose_age=0.5).cmd.tolist() == [0.5, 0.3]


def test_default_range_is_the_barrier_plus_a_few_periods_of_closing():
    r = default_range()
    ds = DEFAULTS['safety_distance'] + 2 * DEFAULTS['look_ahead'] + DEFAULTS['buffer']
    assert ds + DEFAULTS['bias_range'] < r < ds + DEFAULTS['bias_range'] + 0.5
    assert default_range(dict(max_linear=0.2)) < r


def test_head_on_pair_passes_each_on_its_own_filter():
    filters = [RobotFilter(ARENA), RobotFilter(ARENA)]
    history = drive(filters, [(3.0, 5.5, 0.0), (8.0, 5.5, math.pi)], [(8.0, 5.5), (3.0, 5.5)], 40.0)
    assert closest(history) >= DEFAULTS['safety_distance']
    end = history[-1]
    assert math.hypot(end[0][0] - 8.0, end[0][1] - 5.5) < 0.2 and math.hypot(end[1][0] - 3.0, end[1][1] - 5.5) < 0.2


def test_eight_robots_swapping_across_the_centre_keep_the_distance():
    n, c, rad = 8, WORLD / 2, 3.0
    ang = 2 * math.pi * np.arange(n) / n
    start = [(c + rad * math.cos(a), c + rad * math.sin(a), a + math.pi) for a in ang]
    goals = [(c - rad * math.cos(a), c - rad * math.sin(a)) for a in ang]
    filters = [RobotFilter(ARENA) for _ in range(n)]
    history = drive(filters, start, goals, 90.0)
    assert closest(history) >= DEFAULTS['safety_distance']
    assert max(math.hypot(p[0] - g[0], p[1] - g[1]) for p, g in zip(history[-1], goals)) < 0.3


@settings(max_examples=40)
@given(st.lists(st.tuples(st.floats(1.0, WORLD - 1.0), st.floats(1.0, WORLD - 1.0), st.floats(-math.pi, math.pi)),
                min_size=2, max_size=6),
       st.lists(st.tuples(st.floats(-0.5, 0.5), st.floats(-1.5, 1.5)), min_size=6, max_size=6))
def test_the_halves_add_up_to_every_pair_row(poses, wanted):
    # robots in the safe set, each filtering its own command: together they keep the central rows
    poses = np.array(poses)
    f = RobotFilter(ARENA)
    pts = look_ahead_points(poses, f.look_ahead)
    d = pts[:, None, :] - pts[None, :, :]
    if len(poses) > 1 and np.sqrt((d ** 2).sum(-1))[np.triu_indices(len(poses), 1)].min() <= f.point_distance + 0.01:
        return
    filters = [RobotFilter(ARENA) for _ in poses]
    cmds = step_team(filters, poses, wanted[:len(poses)], None)
    u = to_point_velocity(poses[:, 2], cmds[:, 0], cmds[:, 1], f.look_ahead)
    pairs, h = f.pair_barriers(pts)
    for (i, j), hij in zip(pairs, h):
        assert -2 * (pts[i] - pts[j]) @ (u[i] - u[j]) <= f.gamma * hij + 1e-6


def test_pose_ages_inflate_the_barrier_of_a_fresh_neighbour_too():
    # head-on, just outside the barrier with fresh poses: the wanted speed passes; with the
    # neighbour's pose 0.3 s old (or this robot's own) they may be 0.15 m closer, and it slows
    f = RobotFilter(ARENA, bias=0.0)
    pose = (5.0, 5.0, 0.0)
    gap = f.point_distance + 2 * f.look_ahead + 0.3
    now = f.filter(pose, (0.5, 0.0), [(5.0 + gap, 5.0, math.pi, 0.0)]).cmd[0]
    assert now == pytest.approx(0.5)
    old = f.filter(pose, (0.5, 0.0), [(5.0 + gap, 5.0, math.pi, 0.3)]).cmd[0]
    own = f.filter(pose, (0.5, 0.0), [(5.0 + gap, 5.0, math.pi, 0.0)], pose_age=0.3).cmd[0]
    assert old < now - 0.05
    assert own == pytest.approx(old)


def test_a_robot_takes_exactly_its_share_of_a_pair():
    """The closest command within the robot's share: half of the pair's gamma h beside a fresh
    neighbour, the whole of it (over the inflated distance) beside a stale one."""
    f = RobotFilter(ARENA, bias=0.0)
    l, pose = f.look_ahead, (5.0, 5.0, 0.0)
    r = 0.9                                       # m between the look-ahead points
    fresh = f.filter(pose, (0.5, 0.0), [(5.0 + r + 2 * l, 5.0, math.pi, 0.0)]).cmd
    h = r * r - f.point_distance ** 2
    np.testing.assert_allclose(fresh, [0.5 * f.gamma * h / (2 * r), 0.0], atol=1e-5)
    r, age = 1.5, f.pose_timeout + 0.2            # stale: it may have come max_linear * age closer
    stale = f.filter(pose, (0.5, 0.0), [(5.0 + r + 2 * l, 5.0, math.pi, age)]).cmd
    h = r * r - (f.point_distance + f.max_linear * age) ** 2
    np.testing.assert_allclose(stale, [f.gamma * h / (2 * r), 0.0], atol=1e-5)


def test_the_exact_two_variable_qp_agrees_with_cvxopt():
    # random half-planes around the origin (u = 0 feasible, as in the filter) and beyond it
    from formation_safety import qp
    rng = np.random.default_rng(5)
    agree = infeasible = 0
    for k in range(400):
        m = int(rng.integers(1, 14))
        g = rng.normal(size=(m, 2))
        b = rng.normal(loc=0.3 if k % 4 else -0.2, scale=0.5, size=m)
        u0 = rng.normal(scale=2.0, size=2)
        exact = qp.nearest_2d(u0, g, b)
        ref = qp.solve_cvxopt(2.0 * np.eye(2), -2.0 * u0, g, b)
        if ref is None:
            # cvxopt fails on infeasible sets; the exact one must find nothing either
            if exact is None:
                infeasible += 1
            else:
                assert (g @ exact <= b + 1e-7).all()
            continue
        assert exact is not None, (g, b, u0)
        assert (g @ exact <= b + 1e-7).all()
        assert np.linalg.norm(exact - u0) <= np.linalg.norm(ref - u0) + 1e-6
        np.testing.assert_allclose(exact, ref, atol=1e-4)   # cvxopt stops within its own tolerance
        agree += 1
    assert agree > 200 and infeasible > 10


def test_the_exact_qp_edge_cases():
    from formation_safety import qp
    assert qp.nearest_2d([1.0, 2.0], np.zeros((0, 2)), []).tolist() == [1.0, 2.0]
    np.testing.assert_allclose(qp.nearest_2d([2.0, 0.0], [[1.0, 0.0]], [1.0]), [1.0, 0.0])
    # a corner: x <= 1 and y <= 1 from (3, 3)
    np.testing.assert_allclose(qp.nearest_2d([3.0, 3.0], [[1.0, 0.0], [0.0, 1.0]], [1.0, 1.0]), [1.0, 1.0])
    assert qp.nearest_2d([0.0, 0.0], [[1.0, 0.0], [-1.0, 0.0]], [-1.0, -1.0]) is None   # x <= -1 and x >= 1
    assert qp.nearest_2d([0.0, 0.0], [[0.0, 0.0]], [-1.0]) is None


def test_a_robot_beside_a_stale_neighbour_gets_what_the_central_filter_gives_it():
    """The per-robot filter and the central one share the barrier terms (formation_safety.barriers
    and deadlock): a robot whose only neighbour is stale takes the whole pair, as the central
    filter's active robot does beside a robot it does not control (held at u = 0), with the same
    inflation by the neighbour's age, the same walls, caps, right-hand bias and escape. Random
    pairs close together and by the walls, commands within the caps (the central filter passes
    a safe command beyond them as it is); the central filter's QP is cvxopt's (interior point),
    so the two agree to its tolerance."""
    rng = np.random.default_rng(11)
    robot = RobotFilter(ARENA, pose_timeout=0.5)
    central = SafetyFilter(ARENA)
    acted = 0
    for k in range(600):
        me = (rng.uniform(0.2, WORLD - 0.2), rng.uniform(0.2, WORLD - 0.2), rng.uniform(-math.pi, math.pi))
        r, a = rng.uniform(0.45, 1.6), rng.uniform(-math.pi, math.pi)
        other = (me[0] + r * math.cos(a), me[1] + r * math.sin(a), rng.uniform(-math.pi, math.pi))
        wanted = (rng.uniform(-DEFAULTS['max_linear'], DEFAULTS['max_linear']),
                  rng.uniform(-DEFAULTS['max_angular'], DEFAULTS['max_angular']))
        age = rng.uniform(0.6, 1.5)
        now = 0.05 * k
        mine = robot.filter(me, wanted, [other + (age,)], now=now)
        theirs = central.filter([me, other], [wanted, (0.0, 0.0)], active=[True, False], now=now,
                                ages=[0.0, age])
        assert mine.stopped == (0 in theirs.stopped), (me, other, wanted)
        # cvxopt's tolerance on the point velocity (m/s); w is that over the look-ahead distance
        assert np.all(np.abs(mine.cmd - theirs.cmd[0]) <= [2e-4, 2e-4 / DEFAULTS['look_ahead']]), \
            (me, other, wanted, age, mine.cmd, theirs.cmd[0])
        assert mine.escaping == (0 in theirs.escaping)
        acted += mine.acted
    assert 100 < acted < 590                       # the filter acted on many, not on all
