"""Unit tests of formation_common.params, the parameter checks every robot-side package uses."""
import math
from fractions import Fraction

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from formation_common import params as checks

finite = st.floats(allow_nan=False, allow_infinity=False)
anything = st.one_of(st.none(), st.booleans(), st.integers(), st.floats(), st.text(max_size=5),
                     st.lists(st.integers(), max_size=3), st.dictionaries(st.text(max_size=2), st.integers(), max_size=2))


# --- numbers ---------------------------------------------------------------------------------
@pytest.mark.parametrize('value', [True, False, np.bool_(True), '1.0', None, [1.0], {'x': 1}, 1j])
def test_what_is_not_a_number(value):
    assert not checks.is_number(value)
    assert checks.number(value) == 'must be a number, got %r' % (value,)


@pytest.mark.parametrize('value', [0, -3, 2.5, np.float32(1.5), np.int64(7), Fraction(1, 3)])
def test_what_is_a_number(value):
    assert checks.is_number(value) and checks.number(value) is None


@pytest.mark.parametrize('value', [math.nan, math.inf, -math.inf, 10 ** 400])
def test_non_finite_numbers(value):
    assert checks.number(value) == 'must be finite, got %r' % (value,)


@pytest.mark.parametrize('value, bounds, reason', [
    (0, dict(above=0), 'must be > 0, got 0'),
    (-0.5, dict(at_least=0), 'must be >= 0, got -0.5'),
    (1.0, dict(above=0, below=1), 'must be < 1, got 1.0'),
    (1.5, dict(at_most=1), 'must be <= 1, got 1.5'),
    (0.0, dict(at_least=0.0, below=1.0), None),
    (1, dict(at_most=1), None),
    (0.25, dict(above=0.0, below=1.0), None),
])
def test_bounds_are_said(value, bounds, reason):
    assert checks.number(value, **bounds) == reason


@given(v=finite, b=finite)
def test_each_bound_against_the_comparison(v, b):
    assert (checks.number(v, above=b) is None) == (v > b)
    assert (checks.number(v, at_least=b) is None) == (v >= b)
    assert (checks.number(v, below=b) is None) == (v < b)
    assert (checks.number(v, at_most=b) is None) == (v <= b)


@given(value=anything)
def test_a_refusal_says_what_was_given(value):
    reason = checks.number(value, above=0)
    good = isinstance(value, (int, float)) and not isinstance(value, bool) and 0 < value < math.inf \
        and (isinstance(value, float) or value < 2 ** 1024)    # an int a float can hold
    assert (reason is None) == good
    if reason is not None:
        assert reason.startswith('must be ') and reason.endswith('got %r' % (value,))


def test_positive_numbers_name_every_bad_one_in_order():
    values = {'rate': 0, 'gain': 2.0, 'margin': 0, 'timeout': 'x', 'gamma': math.nan, 'bias': -1}
    assert checks.positive_numbers(values, or_zero=('margin', 'bias')) == [
        ('rate', 'must be > 0, got 0'), ('timeout', "must be a number, got 'x'"),
        ('gamma', 'must be finite, got nan'), ('bias', 'must be >= 0, got -1')]
    assert checks.positive_numbers({}) == []
    assert checks.positive_numbers({'a': 1e-300, 'b': 0.0}, or_zero=('b',)) == []


# --- other kinds -----------------------------------------------------------------------------
def test_integer():
    assert checks.integer(0) is None and checks.integer(np.int64(3), at_least=0) is None
    assert checks.integer(-1, at_least=0) == 'must be an integer >= 0, got -1'
    assert checks.integer(True, at_least=0) == 'must be an integer >= 0, got True'
    assert checks.integer(3.0) == 'must be an integer, got 3.0'
    assert checks.integer('3') == "must be an integer, got '3'"


def test_boolean():
    assert checks.boolean(True) is None and checks.boolean(False) is None
    for value in (1, 0, 'true', None):
        assert checks.boolean(value) == 'must be true or false, got %r' % (value,)


@pytest.mark.parametrize('value, good', [('world', True), ('/world', True), ('turtle2/base_link', True),
                                         ('', False), ('/', False), ('//', False), (None, False), (3, False)])
def test_frame(value, good):
    reason = checks.frame(value)
    assert (reason is None) == good
    if not good:
        assert reason == 'must be a non-empty frame name, got %r' % (value,)


@pytest.mark.parametrize('value, reason', [
    ([0, 0, 11, 11], None),
    ((0.0, -1.0, 1.5, 2.0), None),
    ([0, 0, 11], 'must be [xmin, ymin, xmax, ymax], got [0, 0, 11]'),
    ('0 0 1 1', "must be [xmin, ymin, xmax, ymax], got '0 0 1 1'"),
    (None, 'must be [xmin, ymin, xmax, ymax], got None'),
    ([0, 0, math.nan, 1], 'must be [xmin, ymin, xmax, ymax] of finite numbers, got [0, 0, nan, 1]'),
    ([0, False, 1, 1], 'must be [xmin, ymin, xmax, ymax] of finite numbers, got [0, False, 1, 1]'),
    ([5, 0, 1, 11], 'must have xmin < xmax and ymin < ymax, got [5, 0, 1, 11]'),
    ([0, 1, 1, 1], 'must have xmin < xmax and ymin < ymax, got [0, 1, 1, 1]'),
])
def test_workspace(value, reason):
    assert checks.workspace(value) == reason


@given(ws=st.lists(finite, min_size=4, max_size=4))
def test_workspace_is_a_rectangle(ws):
    assert (checks.workspace(ws) is None) == (ws[0] < ws[2] and ws[1] < ws[3])


@pytest.mark.parametrize('value, good', [('turtle0', True), ('a', True), ('A_1_b', True), ('0bad', False),
                                         ('_x', False), ('a/b', False), ('/a', False), ('a b', False),
                                         ('turtle0\n', False),
                                         ('', False), (None, False), (3, False)])
def test_base_name(value, good):
    assert (checks.base_name(value) is None) == good
    if not good:
        assert checks.base_name(value).endswith('got %r' % (value,))


@given(st.text(max_size=8))
def test_base_name_is_what_ros_calls_legal(name):
    legal = bool(name) and name[0].isascii() and name[0].isalpha() \
        and all(c.isascii() and (c.isalnum() or c == '_') for c in name)
    assert (checks.base_name(name) is None) == legal


def test_names():
    assert checks.names(['turtle0', 'turtle1']) is None and checks.names(('a',)) is None
    assert checks.names([]) == 'must be a non-empty list of names, got []'
    assert checks.names('turtle0') == "must be a non-empty list of names, got 'turtle0'"
    assert checks.names(['turtle0', '0bad']) == "'0bad' is not a ROS base name (a letter, then letters, digits or _)"
    assert checks.names(['0bad', 'a/b', 3]).startswith("'0bad', 'a/b', 3 are not ROS base names")
    assert checks.names(['b', 'a', 'b', 'a']) == 'names repeated: a, b'
    assert checks.names(['x', 'x', '1']) == ("'1' is not a ROS base name (a letter, then letters, digits or _); "
                                             'names repeated: x')


@given(st.lists(st.sampled_from(['a', 'b', 'c', '1', 'x/y']), min_size=1, max_size=6))
def test_names_refuses_exactly_bad_or_repeated(value):
    good = all(v in 'abc' for v in value) and len(set(value)) == len(value)
    assert (checks.names(value) is None) == good


def test_named_keeps_only_refusals_with_the_full_name():
    assert checks.named('/turtle2/first_turn_then_move/', [
        ('rate', checks.number(0, above=0)), ('timeout', None), ('frame_id', checks.frame(''))]) == [
        ('/turtle2/first_turn_then_move/rate', 'must be > 0, got 0'),
        ('/turtle2/first_turn_then_move/frame_id', "must be a non-empty frame name, got ''")]
    assert checks.named('~', []) == []


@given(value=anything)
def test_every_check_answers_none_or_a_reason(value):
    for check in (checks.number, checks.integer, checks.boolean, checks.frame, checks.workspace,
                  checks.base_name, checks.names):
        reason = check(value)
        assert reason is None or (isinstance(reason, str) and reason)


def test_settings_merge_defaults_as_floats_or_say_what_is_wrong():
    defaults = {'gain': 1.0, 'margin': 0.0}

    def validate(given):
        return checks.positive_numbers(dict(defaults, **given), or_zero=('margin',))

    assert checks.settings({}, defaults, validate) == {'gain': 1.0, 'margin': 0.0}
    out = checks.settings({'gain': 3}, defaults, validate)
    assert out == {'gain': 3.0, 'margin': 0.0} and type(out['gain']) is float
    with pytest.raises(ValueError, match='unknown parameters: gian, zz'):
        checks.settings({'gian': 3, 'zz': 1}, defaults, validate)
    with pytest.raises(ValueError) as e:
        checks.settings({'gain': 0, 'margin': -1}, defaults, validate)
    assert str(e.value) == 'gain must be > 0, got 0; margin must be >= 0, got -1'


def test_optional_topic():
    for ok in ('', '/robot_poses', 'robot_poses', 'a/b'):
        assert checks.optional_topic(ok) is None, ok
    for bad in ('~robot_poses', 'robot poses', 'x\n', None, 3, ['/a']):
        assert "topic name" in checks.optional_topic(bad), bad


def test_topic_is_never_empty():
    for ok in ('/cmd_vel', 'cmd_vel', 'mobile_base/commands/velocity'):
        assert checks.topic(ok) is None, ok
    for bad in ('', '~cmd_vel', 'cmd vel', None, 3):
        assert "topic name" in checks.topic(bad), bad


def test_node_name_is_a_full_graph_name():
    for ok in ('/turtlesim', '/lab/turtlesim'):
        assert checks.node_name(ok) is None, ok
    for bad in ('turtlesim', '/', '/turtle sim', '/a//b', '/a/', '~turtlesim', None, 3):
        assert "full name" in checks.node_name(bad), bad
