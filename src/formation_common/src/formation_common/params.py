"""Checks of parameter values, ROS-free: the one home of what the workspace's nodes refuse.

Every check takes a value (and what it must satisfy) and returns None when the value is good,
else the reason it is refused as one phrase, what was expected and then what was given:

    >>> number(-1, above=0)
    'must be > 0, got -1'

The caller puts the parameter's full name in front ('~rate: must be > 0, got -1',
'bad parameter /turtle2/first_turn_then_move/rate: must be > 0, got -1'): only the caller knows
where it read the parameter. ``named`` collects the refusals of several checks under one prefix.
"""
import math
import numbers
import re

# A ROS base name as agents, turtles and namespaces use it: no slash, no leading digit.
BASE_NAME = re.compile(r'[A-Za-z][A-Za-z0-9_]*')   # whole string: use fullmatch
BASE_NAME_RULE = 'a letter, then letters, digits or _'


def is_number(value):
    """A real number that is not a bool (True is an int to Python; in a parameter it is a slip).
    numpy's numbers count (its bool_ is no numbers.Real), strings do not."""
    return isinstance(value, numbers.Real) and not isinstance(value, bool)


def number(value, above=None, at_least=None, below=None, at_most=None):
    """A finite real number with value > above, >= at_least, < below, <= at_most (each bound
    only when given)."""
    if not is_number(value):
        return 'must be a number, got %r' % (value,)
    try:
        v = float(value)
    except OverflowError:           # an int beyond the floats
        v = math.inf
    if not math.isfinite(v):
        return 'must be finite, got %r' % (value,)
    for bound, op, refused in ((above, '>', lambda b: v <= b), (at_least, '>=', lambda b: v < b),
                               (below, '<', lambda b: v >= b), (at_most, '<=', lambda b: v > b)):
        if bound is not None and refused(bound):
            return 'must be %s %g, got %r' % (op, bound, value)
    return None


def positive_numbers(values, or_zero=()):
    """[(name, reason)] for every entry of ``values`` ({name: value}) that is not a finite
    number > 0, or >= 0 for the names in ``or_zero``; in the order of ``values``."""
    out = []
    for name, value in values.items():
        reason = number(value, at_least=0) if name in or_zero else number(value, above=0)
        if reason is not None:
            out.append((name, reason))
    return out


def integer(value, at_least=None):
    """A whole number (an int, not a bool; 3.0 is not one), >= at_least when given."""
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        return 'must be an integer%s, got %r' % ('' if at_least is None else ' >= %d' % at_least, value)
    if at_least is not None and value < at_least:
        return 'must be an integer >= %d, got %r' % (at_least, value)
    return None


def boolean(value):
    """true or false (not 0 or 1, not the string 'true')."""
    if not isinstance(value, bool):
        return 'must be true or false, got %r' % (value,)
    return None


def frame(value):
    """A tf frame name: a string with something besides slashes (tf2 drops a leading '/')."""
    if not isinstance(value, str) or not value.strip('/'):
        return 'must be a non-empty frame name, got %r' % (value,)
    return None


def topic(value):
    """A topic name to subscribe or publish: a non-empty string, not private (~), with no
    whitespace (rosgraph's finer rules are the node's to raise at the subscription)."""
    if not isinstance(value, str) or not value or value.startswith('~') or any(c.isspace() for c in value):
        return 'must be a topic name, got %r' % (value,)
    return None


def optional_topic(value):
    """A topic name (``topic``), or '' for none."""
    if value != '' and topic(value) is not None:
        return 'must be a topic name, or empty for none, got %r' % (value,)
    return None


def node_name(value):
    """A node's full graph name: '/' and one or more base names joined by '/' (/turtlesim,
    /lab/turtlesim)."""
    if not isinstance(value, str) or not value.startswith('/') or \
            any(base_name(part) is not None for part in value[1:].split('/')):
        return 'must be a node\'s full name (/turtlesim), got %r' % (value,)
    return None


def workspace(value):
    """An arena [xmin, ymin, xmax, ymax] (a list or tuple) of finite numbers with xmin < xmax
    and ymin < ymax."""
    if not isinstance(value, (list, tuple)) or len(value) != 4:
        return 'must be [xmin, ymin, xmax, ymax], got %r' % (value,)
    for v in value:
        if number(v) is not None:
            return 'must be [xmin, ymin, xmax, ymax] of finite numbers, got %r' % (list(value),)
    if not (value[0] < value[2] and value[1] < value[3]):
        return 'must have xmin < xmax and ymin < ymax, got %r' % (list(value),)
    return None


def base_name(value):
    """A ROS base name (``BASE_NAME``): an agent, a turtle, a namespace of one robot."""
    if not isinstance(value, str) or not BASE_NAME.fullmatch(value):
        return 'must be a ROS base name (%s), got %r' % (BASE_NAME_RULE, value)
    return None


def names(value):
    """A non-empty list (or tuple) of distinct ROS base names, such as a team's agents. Every
    bad and every repeated name is said."""
    if not isinstance(value, (list, tuple)) or not value:
        return 'must be a non-empty list of names, got %r' % (value,)
    bad = [v for v in value if base_name(v) is not None]
    repeated = sorted({v for v in value if isinstance(v, str) and list(value).count(v) > 1})
    reasons = []
    if len(bad) == 1:
        reasons.append('%r is not a ROS base name (%s)' % (bad[0], BASE_NAME_RULE))
    elif bad:
        reasons.append('%s are not ROS base names (%s)' % (', '.join(map(repr, bad)), BASE_NAME_RULE))
    if repeated:
        reasons.append('names repeated: %s' % ', '.join(repeated))
    return '; '.join(reasons) or None


def settings(given, defaults, validate):
    """A tuning dict for a constructor: ``defaults`` updated with ``given``, every value a float.
    Raises ValueError naming every unknown name, or every (name, reason) of ``validate(given)``
    (a function such as one made of ``positive_numbers``)."""
    unknown = set(given) - set(defaults)
    if unknown:
        raise ValueError('unknown parameters: %s' % ', '.join(sorted(unknown)))
    problems = validate(given)
    if problems:
        raise ValueError('; '.join('%s %s' % p for p in problems))
    return {name: float(value) for name, value in dict(defaults, **given).items()}


def named(prefix, checks):
    """[(prefix + name, reason)] for the (name, reason) pairs of ``checks`` whose reason is not
    None: ``named('~', [('rate', number(rate, above=0)), ('frame_id', frame(f))])``."""
    return [(prefix + name, reason) for name, reason in checks if reason is not None]
