"""Unit tests of what the controller says about its inputs (freshness.InputReport) and of its
parameter checks wherever they are read from (params.check_params)."""
import math

from first_turn_then_move.freshness import FRESH, GOAL, MISSING, POSE, STALE, Freshness, InputReport
from first_turn_then_move.params import check_params

UP = {POSE: True, GOAL: True}


def states(pose, goal, age=1.5):
    return {POSE: (pose, None if pose == MISSING else age), GOAL: (goal, None if goal == MISSING else age)}


def levels(out):
    return [level for level, _ in out]


def test_start_up_waiting_is_info_once():
    r = InputReport(1.0)
    out = r.report(states(MISSING, MISSING), UP, 0.0)
    assert out == [('info', 'zero velocity until pose and goal arrive (pose missing, goal missing)')]
    assert r.report(states(MISSING, MISSING), UP, 10.0) == []
    assert r.report(states(FRESH, MISSING, 0.1), UP, 20.0) == []   # goal still to come: said already
    assert r.report(states(FRESH, FRESH, 0.1), UP, 30.0) == []


def test_waiting_again_after_a_time_jump():
    f, r = Freshness(1.0), InputReport(1.0)
    f.update(POSE, 'p', 10.0, 10.0)
    f.update(GOAL, 'g', 10.0, 10.0)
    r.report(f.states(10.5)[1], UP, 0.0)
    _, st, jumped = f.states(5.0)          # time ran backwards: store cleared
    assert jumped
    assert levels(r.report(st, UP, 1.0)) == ['info']


def test_stale_with_a_publisher_warns_after_the_grace_then_throttled_then_fresh_again():
    r = InputReport(1.0, warn_period=5.0, grace=1.0)
    r.report(states(FRESH, FRESH, 0.1), UP, 0.0)
    assert r.report(states(STALE, FRESH), UP, 10.0) == []      # a short stall says nothing
    assert r.report(states(STALE, FRESH), UP, 10.9) == []
    out = r.report(states(STALE, FRESH, 2.4), UP, 11.0)
    assert out == [('warn', 'zero velocity: pose stale (2.40 s old > timeout 1.00 s)')]
    assert r.report(states(STALE, FRESH), UP, 12.0) == []      # throttled
    assert levels(r.report(states(STALE, FRESH), UP, 16.0)) == ['warn']
    assert r.report(states(FRESH, FRESH, 0.1), UP, 17.0) == [('info', 'pose fresh again')]


def test_a_short_stall_that_recovers_says_nothing():
    r = InputReport(1.0, grace=1.0)
    r.report(states(FRESH, FRESH, 0.1), UP, 0.0)
    assert r.report(states(STALE, STALE), UP, 1.0) == []
    assert r.report(states(FRESH, FRESH, 0.1), UP, 1.5) == []
    assert r.report(states(STALE, FRESH), UP, 2.0) == []       # the grace starts again
    assert r.report(states(STALE, FRESH), UP, 2.9) == []


def test_stale_because_the_publisher_left_is_info_once():
    r = InputReport(1.0, grace=1.0)
    r.report(states(FRESH, FRESH, 0.1), UP, 0.0)
    gone = {POSE: True, GOAL: False}
    assert r.report(states(FRESH, STALE), gone, 1.0) == [
        ('info', 'zero velocity: goal stopped (no publisher of it any more)')]
    assert r.report(states(FRESH, STALE), gone, 5.0) == []
    assert r.report(states(FRESH, STALE), gone, 50.0) == []
    # back (a respawned formation node) but still silent: a fault again
    assert r.report(states(FRESH, STALE), UP, 51.0) == []
    assert levels(r.report(states(FRESH, STALE), UP, 52.0)) == ['warn']


def test_each_input_is_throttled_on_its_own():
    r = InputReport(1.0, warn_period=5.0, grace=0.0)
    r.report(states(FRESH, FRESH, 0.1), UP, 0.0)
    assert levels(r.report(states(STALE, FRESH), UP, 1.0)) == ['warn']
    out = r.report(states(STALE, STALE), UP, 2.0)
    assert out and out[0][1].startswith('zero velocity: goal stale')


def test_params_named_with_their_prefix():
    given = {'rate': -5, 'max_angular': float('nan'), 'workspace': [0, 0, 1]}
    values, problems, _ = check_params(lambda n, d: given.get(n, d), '/turtle2/first_turn_then_move/')
    assert values is None
    names = [n for n, _ in problems]
    assert names == ['/turtle2/first_turn_then_move/max_angular', '/turtle2/first_turn_then_move/rate',
                     '/turtle2/first_turn_then_move/workspace']


def test_params_defaults_and_warning():
    values, problems, warnings = check_params(lambda n, d: d)
    assert problems == [] and warnings == []
    params, rate, timeout, frame, ws = values
    assert (rate, timeout, frame, ws) == (20.0, 1.0, 'world', None) and params['max_linear'] == 0.5
    _, _, warnings = check_params(lambda n, d: {'rate': 1.0}.get(n, d))
    assert len(warnings) == 1 and '~angular_gain / ~rate' in warnings[0]
    assert math.isclose(values[1], 20.0)
