"""formation_common.silence: silent only when stale in ROS time and in wall time both."""
from formation_common.silence import silent


def test_silent_needs_both_clocks_past_the_timeout():
    assert silent(2.1, 2.1, 2.0)
    assert not silent(2.1, 0.03, 2.0)       # lags a fast simulated clock: still publishing
    assert not silent(0.5, 10.0, 2.0)       # simulated time stopped: nothing is late
    assert not silent(2.0, 2.0, 2.0)        # at the timeout: not yet
