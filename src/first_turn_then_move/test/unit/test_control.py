"""Unit tests of the ROS-free control law (pytest + hypothesis), closed loop on turtlesim kinematics."""
import math

import pytest
from hypothesis import assume, given, settings, strategies as st

from first_turn_then_move.control import (DEFAULTS, DRIVE, STOP, TURN, FirstTurnThenMove,
                                          angle_diff, clamp, heading_error, min_time_to_goal,
                                          validate_params)
from simulate import simulate, unicycle_step
from headless_turtlesim.kinematics import WORLD   # m, turtlesim's world side

coord = st.floats(min_value=0.0, max_value=WORLD)
yaw = st.floats(min_value=-math.pi, max_value=math.pi)
anything = st.floats(allow_nan=True, allow_infinity=True)


def settle_time(p=DEFAULTS):
    """Extra time the proportional laws need beyond the bang-bang lower bound.

    The speed is proportional below max/gain, so the last part of each phase is an exponential
    approach: ln(cap / (gain * tolerance)) / gain for the drive and for the turn, plus a couple
    of 50 ms command periods of quantisation.
    """
    drive = math.log(p['max_linear'] / (p['linear_gain'] * p['goal_tolerance'])) / p['linear_gain']
    turn = math.log(p['max_angular'] / (p['angular_gain'] * p['angle_tolerance'])) / p['angular_gain']
    return drive + turn + 0.2


TIME_FACTOR = 1.1  # the loop needs at most 1.1 x the lower bound, plus settle_time()


@settings(max_examples=300, deadline=None)
@given(coord, coord, yaw, coord, coord)
def test_reaches_any_goal_without_oscillating(x, y, theta, gx, gy):
    ctrl = FirstTurnThenMove()
    res = simulate(x, y, theta, gx, gy, controller=ctrl)
    dist0 = math.hypot(gx - x, gy - y)
    assert res['time'] is not None, 'never stopped'
    px, py, _ = res['pose']
    assert math.hypot(gx - px, gy - py) <= ctrl.goal_tolerance
    # TURN -> DRIVE -> STOP, at most one extra reorientation.
    assert res['switches'] <= 4, res['modes']
    if dist0 > ctrl.goal_tolerance:
        # Turns first unless it already faces the goal; never drives before that.
        assert res['modes'][0] == (TURN if abs(heading_error(x, y, theta, gx, gy))
                                   >= ctrl.angle_tolerance else DRIVE)
        assert DRIVE in res['modes']
        # Once driving, the distance to the goal never grows (tiny float slack).
        d = res['distances']
        first_drive_step = int(res['modes'].index(DRIVE) * 0.05 / 0.016)
        grow = max([b - a for a, b in zip(d[first_drive_step:], d[first_drive_step + 1:])] + [0])
        assert grow <= 1e-9
    bound = min_time_to_goal(x, y, theta, gx, gy, ctrl.max_linear, ctrl.max_angular)
    assert res['time'] <= TIME_FACTOR * bound + settle_time()


@settings(max_examples=1000, deadline=None)
@given(st.lists(st.tuples(anything, anything, anything, anything, anything), min_size=1,
                max_size=8))
def test_never_exceeds_caps(inputs):
    ctrl = FirstTurnThenMove()
    for args in inputs:
        v, w = ctrl.step(*args)
        assert math.isfinite(v) and math.isfinite(w)
        assert 0.0 <= v <= ctrl.max_linear
        assert abs(w) <= ctrl.max_angular
        if any(math.isnan(a) for a in args):
            assert (v, w) == (0.0, 0.0)


@settings(max_examples=300, deadline=None)
@given(st.floats(min_value=1e-3, max_value=10.0), st.floats(min_value=1e-3, max_value=10.0),
       st.lists(st.tuples(anything, anything, anything, anything, anything), min_size=1,
                max_size=5))
def test_never_exceeds_custom_caps(max_linear, max_angular, inputs):
    ctrl = FirstTurnThenMove(max_linear=max_linear, max_angular=max_angular,
                             linear_gain=1e6, angular_gain=1e6)
    for args in inputs:
        v, w = ctrl.step(*args)
        assert 0.0 <= v <= max_linear and abs(w) <= max_angular


@pytest.mark.parametrize('args', [
    (float('nan'), 0, 0, 1, 1), (0, 0, float('nan'), 1, 1), (0, 0, 0, float('nan'), 1),
    (float('inf'), 0, 0, 1, 1), (0, 0, 0, 1, -float('inf')), (-1e308, 0, 0, 1e308, 0)])
def test_bad_input_gives_zero_and_keeps_mode(args):
    ctrl = FirstTurnThenMove()
    ctrl.step(0, 0, 0, 5, 0)
    mode = ctrl.mode
    assert ctrl.step(*args) == (0.0, 0.0)
    assert ctrl.mode == mode


def test_turns_first_then_drives():
    ctrl = FirstTurnThenMove()
    v, w = ctrl.step(1, 1, 0, 1, 5)      # goal straight left
    assert ctrl.mode == TURN and v == 0.0 and w == pytest.approx(ctrl.max_angular)
    v, w = ctrl.step(1, 1, math.pi, 1, -5)   # goal to the right of a robot facing -x
    assert v == 0.0 and w == pytest.approx(ctrl.max_angular)  # shortest way: +90 deg
    v, w = ctrl.step(1, 1, math.pi / 2, 1, 5)  # now facing it
    assert ctrl.mode == DRIVE and v == pytest.approx(ctrl.max_linear) and abs(w) < 1e-9


def test_hysteresis():
    ctrl = FirstTurnThenMove()
    ctrl.step(0, 0, 0, 5, 0)
    assert ctrl.mode == DRIVE
    # A heading error between the two thresholds keeps driving...
    ctrl.step(0, 0, 0.2, 5, 0)
    assert ctrl.mode == DRIVE
    # ...beyond reorient_angle it turns again, and only returns below angle_tolerance.
    ctrl.step(0, 0, 0.5, 5, 0)
    assert ctrl.mode == TURN
    ctrl.step(0, 0, 0.2, 5, 0)
    assert ctrl.mode == TURN
    ctrl.step(0, 0, 0.01, 5, 0)
    assert ctrl.mode == DRIVE
    # Stop at the goal; a goal that moves less than the margin does not restart it.
    tol, margin = ctrl.goal_tolerance, ctrl.goal_margin
    assert ctrl.step(5 - 0.5 * tol, 0, 0, 5, 0) == (0.0, 0.0) and ctrl.mode == STOP
    assert ctrl.step(5 - tol - 0.5 * margin, 0, 0, 5, 0) == (0.0, 0.0) and ctrl.mode == STOP
    ctrl.step(5 - 2 * (tol + margin), 0, 0, 5, 0)
    assert ctrl.mode != STOP


def test_fresh_controller_uses_tolerance_only():
    ctrl = FirstTurnThenMove()
    assert ctrl.mode is None
    ctrl.step(0, 0, 0, 0.07, 0)  # inside tolerance + margin but outside tolerance
    assert ctrl.mode == DRIVE
    ctrl.reset()
    assert ctrl.mode is None
    assert ctrl.step(0, 0, 0, 0.01, 0) == (0.0, 0.0) and ctrl.mode == STOP


def test_min_time_to_goal():
    assert min_time_to_goal(0, 0, 0, 0, 0, 0.5, 1.5) == 0.0
    assert min_time_to_goal(0, 0, 0, 3, 0, 0.5, 1.5) == pytest.approx(6.0)
    assert min_time_to_goal(0, 0, 0, 0, 1, 0.5, 1.5) == pytest.approx(math.pi / 2 / 1.5 + 2.0)
    assert min_time_to_goal(0, 0, 0, -1, 0, 0.5, 1.5) == pytest.approx(math.pi / 1.5 + 2.0)


@given(coord, coord, yaw, coord, coord)
def test_min_time_is_a_lower_bound(x, y, theta, gx, gy):
    assume(math.hypot(gx - x, gy - y) > 0.2)
    res = simulate(x, y, theta, gx, gy)
    # The loop stops goal_tolerance short of the goal: compare with the bound to that circle.
    lb = min_time_to_goal(x, y, theta, gx, gy, 0.5, 1.5) - DEFAULTS['goal_tolerance'] / 0.5
    assert res['time'] >= lb - 0.05


def test_helpers():
    assert clamp(float('nan'), 1.0) == 0.0
    assert clamp(1e308, 2.0) == 2.0 and clamp(-float('inf'), 2.0) == -2.0
    assert angle_diff(math.pi - 0.1, -math.pi + 0.1) == pytest.approx(-0.2)
    assert heading_error(1, 1, 0, 1, 1) == 0.0
    x, y, th = unicycle_step(0, 0, math.pi - 0.001, 1.0, 1.0)
    assert -math.pi <= th < math.pi and th < 0


@pytest.mark.parametrize('params, name', [
    (dict(max_linear=0), 'max_linear'), (dict(max_angular=-1), 'max_angular'),
    (dict(goal_tolerance=float('nan')), 'goal_tolerance'),
    (dict(angle_tolerance=float('inf')), 'angle_tolerance'),
    (dict(linear_gain='fast'), 'linear_gain'), (dict(goal_margin=-0.1), 'goal_margin'),
    (dict(angular_gain=True), 'angular_gain'),
    (dict(reorient_angle=0.01), 'reorient_angle'), (dict(reorient_angle=4.0), 'reorient_angle'),
])
def test_bad_params(params, name):
    problems = validate_params(params)
    assert problems and problems[0][0] == name
    with pytest.raises(ValueError):
        FirstTurnThenMove(**params)


def test_good_params():
    assert validate_params({}) == []
    assert validate_params(dict(goal_margin=0, max_linear=1)) == []
    with pytest.raises(ValueError):
        FirstTurnThenMove(speed=1.0)
