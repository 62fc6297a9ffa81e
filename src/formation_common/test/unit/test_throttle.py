"""Unit tests of formation_common.throttle: log lines throttled in wall time, per key."""
from formation_common import throttle


class Clock:
    def __init__(self):
        self.t = 100.0

    def __call__(self):
        return self.t


def test_one_line_per_period_per_key():
    clock = Clock()
    t = throttle.Throttle(clock)
    assert t.ready('a', 5.0)
    assert not t.ready('a', 5.0)
    assert t.ready('b', 5.0)              # another key has its own period
    clock.t += 4.9
    assert not t.ready('a', 5.0)
    clock.t += 0.1
    assert t.ready('a', 5.0)              # the period is over: the next one begins now
    clock.t += 1.0
    assert not t.ready('a', 0.5)          # the period is the one of the line logged last


def test_a_key_logged_later_does_not_hold_back_another():
    clock = Clock()
    t = throttle.Throttle(clock)
    assert t.ready('turtle1', 5.0)
    clock.t += 3.0
    assert t.ready('turtle2', 5.0)        # turtle2's first line, 3 s after turtle1's
    clock.t += 2.0
    assert t.ready('turtle1', 5.0)        # turtle1's period is over, whatever turtle2 logged since
    assert not t.ready('turtle2', 5.0)


def test_every_logs_through_the_function_given_and_counts_wall_time():
    lines = []
    key = ('test_throttle', object())    # unique in the process-wide table
    assert throttle.every(60.0, key, lines.append, 'first')
    assert not throttle.every(60.0, key, lines.append, 'second')
    assert throttle.every(60.0, key + ('other',), lines.append, 'third')
    assert lines == ['first', 'third']


def test_wall_time_not_the_simulated_clock(monkeypatch):
    """A simulated clock 50x faster than real time does not shorten the period: the throttle
    reads time.monotonic, whatever rospy's clock says."""
    now = [1000.0]
    monkeypatch.setattr(throttle, '_SHARED', throttle.Throttle(lambda: now[0]))
    lines = []
    for k in range(50):                   # 50 calls in one wall second, 50 s of a fast clock
        throttle.every(5.0, 'fast', lines.append, 'line %d' % k)
        now[0] += 0.02
    assert lines == ['line 0']
