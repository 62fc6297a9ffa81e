"""The emergency stop's state (formation_safety.estop): asked for, it holds until released; a
robot's localization silent past the timeout trips it, a release is refused while one is silent,
naming it; with auto_release a stop it tripped itself ends when every robot is seen again."""
import pytest

from formation_safety.estop import EmergencyStop

AGENTS = ['turtle0', 'turtle1', 'turtle2']


def seen(stop, t, agents=AGENTS):
    for a in agents:
        stop.pose(a, t)


def test_asked_for_it_holds_until_released():
    s = EmergencyStop(AGENTS, 1.0, armed=True)
    seen(s, 0.0)
    assert s.request(True, 0.1) == (True, 'emergency stop: every robot held') and s.stopped
    assert s.reason == 'requested'
    seen(s, 5.0)
    assert s.check(5.0) is None and s.stopped          # nothing ends it but a release
    assert s.request(False, 5.0) == (True, 'released') and not s.stopped and s.reason == ''


def test_a_silent_localization_trips_it_past_the_timeout_only():
    s = EmergencyStop(AGENTS, 1.0, armed=True)
    seen(s, 0.0)
    seen(s, 0.9, ['turtle0', 'turtle2'])
    assert s.check(1.0) is None                         # turtle1 silent 1.0 s: not more than the timeout
    assert s.check(1.05) == 'stopped' and s.stopped
    assert 'turtle1 for 1.05 s' in s.reason and 'turtle0' not in s.reason


def test_not_armed_it_does_not_trip_by_itself():
    s = EmergencyStop(AGENTS, 1.0)                        # the team still starting up
    seen(s, 0.0)
    assert s.check(5.0) is None and not s.stopped
    s.arm()                                               # the formation has started
    assert s.check(5.0) == 'stopped'


def test_a_localization_that_only_lags_the_simulated_clock_is_not_silent():
    s = EmergencyStop(AGENTS, 1.0, armed=True)
    for a in AGENTS:
        s.pose(a, 0.0, 100.0)
    # 5 s of simulated time but 0.2 s of wall time later (real_time_factor 0 on a loaded machine)
    assert s.silent(5.0, 100.2) == [] and s.check(5.0, 100.2) is None
    assert s.check(5.0, 101.5) == 'stopped'                # silent in both: stopped
    assert 'turtle0 for 5.00 s' in s.reason


def test_a_robot_never_seen_does_not_trip_it():
    s = EmergencyStop(AGENTS, 1.0, armed=True)
    seen(s, 0.0, ['turtle0'])
    assert s.check(0.5) is None
    seen(s, 10.0, ['turtle0'])
    assert s.check(10.0) is None and not s.stopped      # turtle1, turtle2 still starting up


def test_a_release_is_refused_while_a_robot_is_silent():
    s = EmergencyStop(AGENTS, 1.0, armed=True)
    seen(s, 0.0)
    seen(s, 2.0, ['turtle0', 'turtle1'])
    assert s.check(2.0) == 'stopped'
    ok, msg = s.request(False, 2.0)
    assert not ok and 'turtle2 for 2.00 s' in msg and s.stopped
    s.pose('turtle2', 2.5)
    assert s.check(2.6) is None and s.stopped           # latched: seen again is not enough
    assert s.request(False, 2.6) == (True, 'released')


def test_auto_release_ends_only_a_stop_it_tripped_itself():
    s = EmergencyStop(AGENTS, 1.0, auto_release=True, armed=True)
    seen(s, 0.0)
    seen(s, 2.0, ['turtle0', 'turtle1'])
    assert s.check(2.0) == 'stopped'
    assert s.check(2.1) is None                         # turtle2 still silent
    s.pose('turtle2', 2.2)
    assert s.check(2.2) == 'released' and not s.stopped
    s.request(True, 3.0)                                 # asked for: never released by itself
    seen(s, 3.5)
    assert s.check(3.5) is None and s.stopped
    seen(s, 10.0, ['turtle0', 'turtle1'])
    assert s.check(10.0) is None and s.reason == 'requested'   # already stopped: the reason stays


def test_forget_and_no_timeout():
    s = EmergencyStop(AGENTS, 1.0, armed=True)
    seen(s, 100.0)
    s.forget()                                            # time went back: nobody counts as silent
    assert s.check(1.0) is None
    off = EmergencyStop(AGENTS, 0.0, armed=True)
    seen(off, 0.0)
    assert off.check(100.0) is None                       # 0: never by itself
    with pytest.raises(ValueError):
        EmergencyStop(AGENTS, -1.0)
