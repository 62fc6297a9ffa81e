"""Unit tests of the pose/goal freshness bookkeeping."""
from formation_common.geometry import quaternion_yaw
from first_turn_then_move.freshness import GOAL, POSE, Freshness

import math
import pytest


def test_missing_then_fresh_then_stale():
    f = Freshness(1.0)
    values, problems, jumped = f.check(10.0)
    assert values is None and problems == ['pose missing', 'goal missing'] and not jumped
    f.update(POSE, 'p', 10.0, 10.0)
    f.update(GOAL, 'g', 0.0, 10.2)   # unset stamp: received now
    values, problems, _ = f.check(10.5)
    assert values == {POSE: 'p', GOAL: 'g'} and problems == []
    values, problems, _ = f.check(11.1)
    assert values is None and len(problems) == 1 and problems[0].startswith('pose stale')
    values, problems, _ = f.check(11.3)
    assert [p.split()[0] for p in problems] == ['pose', 'goal']


def test_time_jump_backwards_drops_everything():
    f = Freshness(1.0)
    f.update(POSE, 'p', 100.0, 100.0)
    f.update(GOAL, 'g', 100.0, 100.0)
    assert f.check(100.1)[0] is not None
    values, problems, jumped = f.check(3.0)   # the bag looped
    assert jumped and values is None and problems == ['pose missing', 'goal missing']
    f.update(POSE, 'p2', 3.0, 3.0)
    f.update(GOAL, 'g2', 3.0, 3.0)
    assert f.check(3.1) == ({POSE: 'p2', GOAL: 'g2'}, [], False)


def test_future_stamp_counts_as_jump_but_small_skew_does_not():
    f = Freshness(1.0)
    f.update(POSE, 'p', 5.02, 5.0)   # another node's clock a tick ahead: fine
    f.update(GOAL, 'g', 5.0, 5.0)
    assert f.check(5.0)[0] is not None
    f.update(GOAL, 'g', 50.0, 5.0)   # far in the future
    values, _, jumped = f.check(5.05)
    assert jumped and values is None


def test_quaternion_yaw():
    assert quaternion_yaw(0, 0, 0, 1) == 0.0
    assert quaternion_yaw(0, 0, math.sqrt(.5), math.sqrt(.5)) == pytest.approx(math.pi / 2)
    assert quaternion_yaw(0, 0, 2, 2) == pytest.approx(math.pi / 2)   # not normalised
    assert quaternion_yaw(0, 0, 0, 0) is None
    assert quaternion_yaw(0, 0, float('nan'), 1) is None
