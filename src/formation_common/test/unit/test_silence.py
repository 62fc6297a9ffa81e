"""formation_common.silence: silent only when stale in ROS time and in wall time both."""
from formation_common.silence import silent


def test_silent_needs_both_clocks_past_the_timeout():
    assert silent(2.1, 2.1, 2.0)
    assert not silent(2.1, 0.03, 2.0)       # lags a fast simulated clock: still publishing
    assert not silent(0.5, 10.0, 2.0)       # simulated time stopped: nothing is late
    assert not silent(2.0, 2.0, 2.0)        # at the timeout: not yet


def test_latest_keeps_each_streams_latest_times_and_finds_the_silent_ones_in_order():
    from formation_common.silence import Latest
    seen = Latest(2.0)
    assert seen.note('b', 1.0, 100.0) is None
    assert seen.note('a', 1.5, 100.5) is None
    assert seen.note('b', 1.2, 100.2) == 1.0          # the previous stamp, for a "went backwards" warning
    assert 'a' in seen and 'c' not in seen
    assert seen.stamp('b') == 1.2 and seen.stamp('c') is None
    # stale in ROS time and in wall time both; the keys asked for, in their order; unseen ones left out
    assert seen.silent(['a', 'b', 'c'], 3.4, 102.3) == [('b', 3.4 - 1.2)]
    assert seen.silent(['a', 'b'], 3.4, 101.0) == []    # only lags a fast clock: not silent
    assert seen.silent(['a', 'b'], 3.0, 110.0) == []    # simulated time stopped: nothing is late
    assert [k for k, _ in seen.silent(['c', 'b', 'a'], 5.0, 105.0)] == ['b', 'a']
    # on wall time (no wall given) the stamp is the arrival too
    wall = Latest(1.0)
    wall.note('r', 10.0)
    assert wall.silent(['r'], 10.5) == [] and wall.silent(['r'], 11.5) == [('r', 1.5)]
    seen.forget()
    assert 'b' not in seen and seen.silent(['a', 'b'], 50.0, 150.0) == []
    never = Latest(0.0)                                 # a timeout of 0: never silent
    never.note('r', 0.0)
    assert never.silent(['r'], 1e6) == []
