"""Unit tests of the safety barrier filter (formation_safety)."""
import math

import numpy as np
import pytest
from hypothesis import assume, given, settings, strategies as st

from formation_safety import (DEFAULTS, Blocked, SafetyFilter, look_ahead_points,
                              to_point_velocity, to_unicycle, validate)
from formation_safety.deadlock import HELD_FRACTION, HOLD_RELEASE, Escape
from headless_turtlesim.kinematics import WORLD, unicycle_step

ARENA = (0.0, 0.0, WORLD, WORLD)   # a square arena of turtlesim's size

TOL = 1e-6


def barrier_violations(f, poses, cmd, tol=TOL):
    """Every pair, wall and cap condition the filtered command breaks (empty list: none)."""
    points = look_ahead_points(poses, f.look_ahead)
    u = to_point_velocity(poses[:, 2], cmd[:, 0], cmd[:, 1], f.look_ahead)
    bad = []
    pairs, h = f.pair_barriers(points)
    for (i, j), hij in zip(pairs, h):
        d = points[i] - points[j]
        lhs = -2.0 * d @ (u[i] - u[j])
        if lhs > f.gamma * hij + tol:
            bad.append(('pair', i, j, lhs, f.gamma * hij))
    for k, n, hk in zip(*f.wall_barriers(points)):
        if -n @ u[k] > f.gamma * hk + tol:
            bad.append(('wall', k, -n @ u[k], f.gamma * hk))
    if (np.abs(cmd[:, 0]) > f.max_linear + tol).any() or (np.abs(cmd[:, 1]) > f.max_angular + tol).any():
        bad.append(('cap', cmd))
    return bad


def safe_poses(draw, n, f):
    xy = draw(st.lists(st.tuples(st.floats(0.5, 10.5), st.floats(0.5, 10.5)), min_size=n, max_size=n))
    th = draw(st.lists(st.floats(-math.pi, math.pi), min_size=n, max_size=n))
    poses = np.column_stack((np.array(xy), th))
    points = look_ahead_points(poses, f.look_ahead)
    _, h = f.pair_barriers(points)
    _, _, hw = f.wall_barriers(points)
    assume((h >= 0).all() and (hw >= 0).all())
    return poses


@st.composite
def scenes(draw):
    f = SafetyFilter(ARENA)
    n = draw(st.integers(2, 6))
    poses = safe_poses(draw, n, f)
    wanted = np.column_stack((draw(st.lists(st.floats(-0.5, 0.5), min_size=n, max_size=n)),
                              draw(st.lists(st.floats(-1.5, 1.5), min_size=n, max_size=n))))
    return f, poses, wanted


def test_qp_at_its_iteration_limit_by_a_wall_is_not_infeasible():
    """Found by hypothesis: cvxopt ends 'unknown' here (two robots, one by the bottom wall);
    u = 0 is feasible, so no robot may be stopped."""
    f = SafetyFilter(ARENA)
    poses = np.array([[1.09960938, 0.5, 0.0], [1.5, 1.5, -2.0]])
    wanted = np.array([[0.15649414, 0.0], [0.25, 1.5]])
    r = f.filter(poses, wanted)
    assert r.stopped == []
    assert barrier_violations(f, poses, r.cmd) == []


@st.composite
def crowded(draw):
    """Robots packed into a 2.5 m square, so that many constraints are active."""
    f = SafetyFilter(ARENA)
    n = draw(st.integers(3, 6))
    xy = draw(st.lists(st.tuples(st.floats(4.0, 6.5), st.floats(4.0, 6.5)), min_size=n, max_size=n))
    th = draw(st.lists(st.floats(-math.pi, math.pi), min_size=n, max_size=n))
    poses = np.column_stack((np.array(xy), th))
    _, h = f.pair_barriers(look_ahead_points(poses, f.look_ahead))
    assume((h >= 0).all())
    # everyone drives for the centre of the square, as in a swap
    wanted = np.column_stack((np.full(n, 0.5), np.zeros(n)))
    return f, poses, wanted


@settings(max_examples=150, deadline=None)
@given(scenes())
def test_filtered_velocities_keep_every_barrier(scene):
    f, poses, wanted = scene
    r = f.filter(poses, wanted)
    assert r.stopped == []      # inside the safe set the QP is always feasible (u = 0 is)
    assert barrier_violations(f, poses, r.cmd) == []


@settings(max_examples=100, deadline=None)
@given(crowded())
def test_crowded_scenes_keep_every_barrier(scene):
    f, poses, wanted = scene
    r = f.filter(poses, wanted)
    assert r.stopped == []
    assert barrier_violations(f, poses, r.cmd) == []


@settings(max_examples=100, deadline=None)
@given(scenes())
def test_safe_wanted_velocities_pass_unchanged(scene):
    f, poses, wanted = scene
    plain = SafetyFilter(ARENA, bias=0.0)
    r = plain.filter(poses, wanted)
    if barrier_violations(plain, poses, wanted, tol=-1e-6) == []:     # safe, with room to spare
        np.testing.assert_allclose(r.cmd, wanted, atol=1e-9)
        assert not r.acted.any()
    elif barrier_violations(plain, poses, wanted):
        assert r.acted.any()
    else:
        # on a barrier's edge within the QP's tolerance (found by hypothesis: two points exactly
        # the barrier distance apart, one creeping closer at 5e-7 m/s; cvxopt moved another
        # robot by 1e-4 m/s): either answer, but a safe one
        assert barrier_violations(plain, poses, r.cmd) == []


@given(st.floats(-math.pi, math.pi), st.floats(-1, 1), st.floats(-2, 2), st.floats(0.01, 0.5))
def test_point_velocity_round_trip(theta, v, w, l):
    u = to_point_velocity([theta], [v], [w], l)
    v2, w2 = to_unicycle([theta], u, l)
    assert math.isclose(v2[0], v, abs_tol=1e-9) and math.isclose(w2[0], w, abs_tol=1e-9)


def drive(f, poses, wanted_fn, seconds, dt_cmd=0.05, dt=0.016):
    """Closed loop of the filter on turtlesim's unicycle steps; returns the pose history."""
    poses = np.array(poses, float)
    history, t, next_cmd = [poses.copy()], 0.0, 0.0
    cmd = np.zeros((len(poses), 2))
    while t < seconds:
        if t >= next_cmd - 1e-9:
            cmd = f.filter(poses, wanted_fn(poses)).cmd
            next_cmd += dt_cmd
        for k in range(len(poses)):
            x, y, th = unicycle_step(*poses[k], *cmd[k], dt)
            poses[k] = (x, y, th)
        history.append(poses.copy())
        t += dt
    return np.array(history)


def min_distance(history):
    return min(SafetyFilter.closest_approach(p)[0] for p in history)


def towards(goals, speed=0.5, gain=3.0):
    """A wanted command that points each robot at its goal (a plain proportional law)."""
    goals = np.asarray(goals, float)

    def fn(poses):
        d = goals - poses[:, :2]
        err = np.arctan2(d[:, 1], d[:, 0]) - poses[:, 2]
        err = np.arctan2(np.sin(err), np.cos(err))
        dist = np.hypot(*d.T)
        v = np.clip(gain * dist * np.maximum(0.0, np.cos(err)), 0.0, speed)
        return np.column_stack((v, np.clip(4.0 * err, -1.5, 1.5)))
    return fn


def test_head_on_keeps_distance_and_passes():
    f = SafetyFilter(ARENA)
    start = [[3.0, 5.5, 0.0], [8.0, 5.5, math.pi]]
    goals = [[8.0, 5.5], [3.0, 5.5]]
    history = drive(f, start, towards(goals), 40.0)
    assert min_distance(history) >= DEFAULTS['safety_distance']
    final = history[-1][:, :2]
    assert np.hypot(*(final - goals).T).max() < 0.05, final   # the right bias broke the deadlock


def test_head_on_without_bias_deadlocks():
    # the same scene with the deadlock rule off: safe, but stuck (why the bias exists). Along y:
    # a heading of pi is not kept exactly by turtlesim's step (its PI is 3.14159265, the wrap
    # moves it by 4e-9), and that asymmetry alone would break the tie.
    f = SafetyFilter(ARENA, bias=0.0)
    start = [[5.5, 3.0, math.pi / 2], [5.5, 8.0, -math.pi / 2]]
    goals = [[5.5, 8.0], [5.5, 3.0]]
    history = drive(f, start, towards(goals), 30.0)
    assert min_distance(history) >= DEFAULTS['safety_distance']
    assert np.hypot(*(history[-1][:, :2] - goals).T).max() > 2.0


def test_unfiltered_head_on_collides():
    # the check above can fail: with no filter the same robots meet
    plain = towards([[8.0, 5.5], [3.0, 5.5]])

    class NoFilter:
        def filter(self, poses, wanted):
            return type('R', (), dict(cmd=wanted))
    history = drive(NoFilter(), [[3.0, 5.5, 0.0], [8.0, 5.5, math.pi]], plain, 20.0)
    assert min_distance(history) < 0.1


def test_wall_is_kept():
    f = SafetyFilter(ARENA)
    history = drive(f, [[5.0, 5.0, 0.0]], lambda poses: np.array([[0.5, 0.0]]), 30.0)
    x = history[:, 0, 0]
    assert x.max() <= f.world[2] - DEFAULTS['wall_margin'] + 1e-6
    # facing the wall its look-ahead point is l ahead of the centre: it stops 2 l short of the margin
    assert x.max() > f.world[2] - DEFAULTS['wall_margin'] - 2 * f.look_ahead - 0.05


def test_infeasible_robots_stop_and_the_rest_are_filtered():
    f = SafetyFilter(ARENA)
    # robot 0 is too close to two still robots (not ours) on either side: it cannot separate from
    # both, so it stops; robot 3 far away keeps its wanted command
    poses = np.array([[5.0, 5.0, 0.0], [5.3, 5.0, math.pi], [4.7, 5.0, 0.0], [1.5, 1.5, 0.0]])
    wanted = np.array([[0.5, 0.0], [0.0, 0.0], [0.0, 0.0], [0.3, 0.2]])
    r = f.filter(poses, wanted, active=[True, False, False, True])
    assert r.stopped == [0]
    np.testing.assert_allclose(r.cmd[0], 0.0)
    np.testing.assert_allclose(r.cmd[3], wanted[3], atol=1e-6)


def test_too_close_pair_separates():
    # late poses left two robots closer than allowed: the filter backs them apart, it does not freeze them
    f = SafetyFilter(ARENA)
    history = drive(f, [[5.0, 5.0, 0.0], [5.4, 5.0, math.pi]], lambda poses: np.array([[0.3, 0.0], [0.3, 0.0]]), 5.0)
    # the barrier acts on the look-ahead points: their distance never shrinks and ends safe
    d = [float(np.hypot(*np.subtract(*look_ahead_points(p, f.look_ahead)))) for p in history]
    assert min(d) >= d[0] - 1e-3 and d[-1] >= f.point_distance


def test_inactive_robot_is_an_obstacle_and_left_alone():
    f = SafetyFilter(ARENA)
    poses = np.array([[5.0, 5.0, 0.0], [6.2, 5.0, math.pi]])
    wanted = np.array([[0.5, 0.0], [0.4, 0.0]])
    r = f.filter(poses, wanted, active=[True, False])
    np.testing.assert_allclose(r.cmd[1], wanted[1])            # not ours: passed through
    assert r.acted[0]                                          # robot 0 alone keeps the pair apart
    assert barrier_violations(f, poses, np.array([r.cmd[0], [0.0, 0.0]])) == []


def test_blocked_robot_is_reported_once_after_the_delay():
    b = Blocked(2, after=5.0)
    poses = np.array([[5.0, 5.0, 0.0], [7.0, 5.0, 0.0]])
    wanted = np.array([[0.5, 0.0], [0.5, 0.0]])
    cmd = np.array([[0.0, 0.0], [0.5, 0.0]])
    reports = [b.update(t * 0.05, poses, wanted, cmd) for t in range(200)]
    assert [k for r in reports for k in r] == [0]
    assert [i for i, r in enumerate(reports) if r] == [100]
    assert b.update(10.0, poses, wanted, wanted) == [] and b.held_for(10.0) == [0.0, 0.0]


def test_bad_parameters_are_named():
    assert [p[0] for p in validate(dict(safety_distance=-0.5))] == ['safety_distance']
    assert [p[0] for p in validate(dict(gamma=float('nan'), bias=-1))] == ['gamma', 'bias']
    assert validate({}) == []



def test_escape_moves_a_held_robot_away_and_ends():
    f = SafetyFilter(ARENA)
    # two robots head-on at the barrier, both wanting to drive into each other
    poses = np.array([[5.0, 5.5, 0.0], [5.0 + f.point_distance + 2 * f.look_ahead - 0.01, 5.5, math.pi]])
    wanted = np.array([[0.3, 0.0], [0.3, 0.0]])
    f.bias = 0.0                                   # no swerve: held for sure
    t, res = 0.0, None
    while t < f.escape_after + 0.2:
        res = f.filter(poses, wanted, now=t)
        t += 0.05
    assert res.escaping == [0, 1]
    assert (res.cmd[:, 0] < -0.05).all(), res.cmd   # each backs away (facing its neighbour)
    # far apart: the escape ends at once and the wanted commands pass again
    res = f.filter(np.array([[2.0, 5.5, 0.0], [9.0, 5.5, math.pi]]), wanted, now=t)
    assert res.escaping == [] and np.allclose(res.cmd, wanted)


def test_escape_is_not_stretched_by_time_going_back():
    f = SafetyFilter(ARENA, bias=0.0)
    poses = np.array([[5.0, 5.5, 0.0], [5.0 + f.point_distance + 2 * f.look_ahead - 0.01, 5.5, math.pi]])
    wanted = np.array([[0.3, 0.0], [0.3, 0.0]])
    for k in range(40):
        res = f.filter(poses, wanted, now=100.0 + 0.05 * k)
    assert res.escaping
    res = f.filter(poses, wanted, now=1.0)          # a restarted simulator: ROS time back to 1 s
    assert res.escaping == []


def test_an_approaching_pair_is_slowed_exactly_to_the_barrier_rate():
    """Safe is not enough: the filter must give the closest safe command, so a robot driving at
    another is slowed exactly to -2 d'(u_i - u_j) = gamma h, no further (a filter twice as
    cautious keeps every barrier too, and every other test)."""
    f = SafetyFilter(ARENA, bias=0.0)
    l = f.look_ahead
    # robot 0 drives at a robot that is not ours (standing still): the whole row is robot 0's
    r = 0.9                                       # m between the look-ahead points
    poses = np.array([[5.0, 5.0, 0.0], [5.0 + r + 2 * l, 5.0, math.pi]])
    h = r * r - f.point_distance ** 2
    out = f.filter(poses, np.array([[0.5, 0.0], [0.0, 0.0]]), active=[True, False])
    np.testing.assert_allclose(out.cmd[0], [f.gamma * h / (2 * r), 0.0], atol=1e-5)
    # both ours, head-on at full speed: each takes half the closing speed the barrier allows
    r = 1.0
    poses = np.array([[5.0, 5.0, 0.0], [5.0 + r + 2 * l, 5.0, math.pi]])
    h = r * r - f.point_distance ** 2
    out = f.filter(poses, np.array([[0.5, 0.0], [0.5, 0.0]]))
    np.testing.assert_allclose(out.cmd, [[f.gamma * h / (4 * r), 0.0]] * 2, atol=1e-5)


def test_old_poses_widen_the_pair_barrier_by_what_both_could_drive():
    """A pair's barrier distance grows by max_linear times the sum of the two poses' ages."""
    f = SafetyFilter(ARENA)
    points = np.array([[3.0, 5.0], [4.0, 5.0], [8.0, 8.0]])
    _, h0 = f.pair_barriers(points)
    _, h = f.pair_barriers(points, ages=np.array([0.1, 0.3, 0.0]))
    ds = f.point_distance + f.max_linear * 0.4
    assert math.isclose(h[0], 1.0 - ds ** 2)
    assert math.isclose(h[1], h0[1] - ((f.point_distance + 0.05) ** 2 - f.point_distance ** 2))
    assert math.isclose(h[2], h0[2] - ((f.point_distance + 0.15) ** 2 - f.point_distance ** 2))


def test_central_filter_slows_an_approach_sooner_on_old_poses():
    """Two robots head-on, 1.0 m apart (safe with fresh poses at full speed): with 0.2 s old
    poses each may already be 0.1 m closer, and the filter must slow them."""
    f = SafetyFilter(ARENA, bias=0.0)
    poses = np.array([[4.0, 5.0, 0.0], [5.2, 5.0, math.pi]])
    wanted = np.array([[0.5, 0.0], [0.5, 0.0]])
    fresh = f.filter(poses, wanted)
    old = f.filter(poses, wanted, ages=[0.2, 0.2])
    assert old.cmd[:, 0].max() < fresh.cmd[:, 0].min() - 0.05
    assert old.acted.all()


def _escape_after_periods(ratios, period=0.05):
    """Feeds Escape.note_held one robot wanting its point to move at 0.3 m/s and let move at
    ratio x that, one period each; returns the time its escape began, or None."""
    e = Escape(0.7, 0.3, 0.5, escape_after=1.0, escape_time=1.0)
    want = np.array([[0.3, 0.0]])
    for k, ratio in enumerate(ratios):
        now = k * period
        e.note_held(want, ratio * want, np.array([True]), np.array([False]), now, ['r'])
        if 'r' in e.escape_until:
            return now
    return None


def test_a_hold_survives_short_let_throughs_under_the_release_fraction():
    # the knot of series 3 on noisy bases (Kobuki seed 17): held at 5 % of the wanted speed, the
    # noisy poses let one period in ten through at 25 %; each such period used to end the hold,
    # so no robot ever backed away
    assert HELD_FRACTION < 0.25 < HOLD_RELEASE
    assert _escape_after_periods(([0.05] * 9 + [0.25]) * 6) == pytest.approx(1.0)


def test_a_let_through_over_the_release_fraction_ends_the_hold():
    assert _escape_after_periods(([0.05] * 9 + [0.5]) * 6) is None     # moving half the time: not held
    assert _escape_after_periods([0.25] * 60) is None                   # a hold begins under 10 % only
    assert _escape_after_periods([0.05] * 60) == pytest.approx(1.0)


def test_escape_time_backs_off_the_same_distance_at_any_cap():
    from formation_safety.decentralized import RobotFilter
    for make in (SafetyFilter, RobotFilter):
        assert make(ARENA).escape_time == pytest.approx(1.0)                   # 0.5 m/s: 1 s
        assert make(ARENA, max_linear=0.2).escape_time == pytest.approx(2.5)   # a Burger's 0.2 m/s
        assert make(ARENA, max_linear=0.2, escape_time=0.7).escape_time == 0.7  # given: as given
        assert make(ARENA, max_linear=0.2).escape.escape_time == pytest.approx(2.5)


def test_the_robot_filter_node_leaves_an_unset_escape_time_to_the_caps():
    from formation_safety.robot_filter_node import read_params
    given = {'workspace': list(ARENA), 'max_linear': 0.2}
    filt, _, problems = read_params(lambda name, default: given.get(name, default))
    assert not [p for p in problems if p[1]], problems
    assert filt.escape_time == pytest.approx(2.5)
    given['escape_time'] = 1.5
    assert read_params(lambda name, default: given.get(name, default))[0].escape_time == 1.5


def test_both_filter_nodes_read_the_tuning_once_each_and_an_unset_escape_time_not_at_all():
    from formation_safety.defaults import DEFAULTS, read_params
    asked = []

    def get(name, default, given={'gamma': 4.0}):
        asked.append(name)
        return given.get(name, default)
    values = read_params(get)
    assert sorted(asked) == sorted(DEFAULTS)            # every name asked for, once
    assert 'escape_time' not in values and values['gamma'] == 4.0
    assert values == {k: v for k, v in DEFAULTS.items() if k != 'escape_time'} | {'gamma': 4.0}
    assert read_params(lambda name, default: 2.0 if name == 'escape_time' else default)['escape_time'] == 2.0
