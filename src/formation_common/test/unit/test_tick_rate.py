"""formation_common.tick.TickRate under simulated time (rospy's time set by hand, no master):
ticks at fixed multiples of the period, woken by the first clock at or past each, with no slip
when the clock moves between the tick and the next sleep (rospy.Rate's slip)."""
import threading
import time

import pytest
import rospy
import rospy.rostime

from formation_common.tick import TickRate

STEP = 0.016     # turtlesim's step


@pytest.fixture
def sim_clock():
    saved = rospy.rostime._rostime_current, rospy.rostime._rostime_initialized
    rospy.rostime.set_rostime_initialized(True)
    rospy.rostime._set_rostime(rospy.Time(0))
    yield lambda t: rospy.rostime._set_rostime(rospy.Time.from_sec(t))
    rospy.rostime._rostime_current, rospy.rostime._rostime_initialized = saved


def run_clock(set_time, ticks, n_steps, late=False, expect=None, steps=None):
    """Steps a clock of STEP; returns the time each tick saw. ``late``: after each tick the
    sleeper works on until the clock has moved one step more before it sleeps again.

    No wall-clock sleep stands in for synchronisation: at a step that reaches the next expected
    tick (``expect``, default EXPECTED), the stepper waits (up to 5 s) for the sleeper to record
    a tick before it steps on; between those it steps at once (a sleeper that misses a clock
    would record a later time, and the comparison fails). ``steps``: the steps the clock is set
    at (default every one)."""
    expect = EXPECTED if expect is None else expect
    rate = TickRate(20.0)
    seen = []
    cond = threading.Condition()
    done = threading.Event()

    def loop():
        for _ in range(ticks):
            rate.sleep()
            t = rospy.rostime.get_rostime()
            with cond:
                seen.append(round(t.to_sec(), 3))
                cond.notify_all()
            while late and rospy.rostime.get_rostime() == t:
                time.sleep(0.001)
        done.set()
    th = threading.Thread(target=loop, daemon=True)
    th.start()
    for k in range(1, n_steps + 1):
        if steps is not None and k not in steps:
            continue
        if done.is_set():
            break
        set_time(k * STEP)
        with cond:
            n = len(seen)
            if n < len(expect) and k * STEP >= expect[n] - 1e-9:
                cond.wait_for(lambda: len(seen) > n, timeout=5.0)
    th.join(5.0)
    return seen


# the first step at or past 0.05, 0.10, 0.15, ...
EXPECTED = [0.064, 0.112, 0.16, 0.208, 0.256, 0.304]


def test_ticks_are_fixed_multiples_of_the_period(sim_clock):
    assert run_clock(sim_clock, 6, 40) == EXPECTED


def test_a_sleeper_late_by_a_step_does_not_drift(sim_clock):
    # the next tick is the last one plus the period, not the time the sleep started plus it
    assert run_clock(sim_clock, 6, 40, late=True) == EXPECTED


def test_time_going_back_raises(sim_clock):
    sim_clock(1.0)
    rate = TickRate(20.0)
    err = []

    def loop():
        try:
            rate.sleep()
        except rospy.ROSTimeMovedBackwardsException as e:
            err.append(e)
    th = threading.Thread(target=loop, daemon=True)
    th.start()
    time.sleep(0.05)
    sim_clock(0.5)
    th.join(2.0)
    assert err, 'no ROSTimeMovedBackwardsException'


def test_ticks_are_multiples_of_the_period_whenever_the_driver_started(sim_clock):
    # a driver started at 0.032 s (or restarted) ticks at 0.05, 0.10, ... as one started at 0:
    # the simulator's once-per-period /clock (~publish_period) comes at exactly those steps
    sim_clock(0.032)
    assert run_clock(sim_clock, 6, 40) == EXPECTED


# headless_turtlesim.pacing.publish_due(step, 50 ms): the steps of a /clock once per 50 ms
PUBLISHED = {1, 4, 7, 10, 13, 16, 19, 22, 25}


def test_a_clock_once_per_period_gives_the_same_ticks(sim_clock):
    sim_clock(0.032)
    assert run_clock(sim_clock, 6, 40, steps=PUBLISHED) == EXPECTED


def test_loop_publisher_is_synchronous_on_sim_time_and_queued_on_wall_time(monkeypatch, sim_clock):
    from formation_common import tick
    made = []
    monkeypatch.setattr(rospy, 'Publisher', lambda topic, cls, **kw: made.append((topic, kw)))
    tick.loop_publisher('cmd_vel', object)                      # sim_clock: simulated time
    monkeypatch.setattr(rospy.rostime, 'is_wallclock', lambda: True)
    tick.loop_publisher('cmd_vel', object)
    tick.loop_publisher('robot_pose', object, wall_queue=10)
    assert made == [('cmd_vel', {'queue_size': None}), ('cmd_vel', {'queue_size': 1}),
                    ('robot_pose', {'queue_size': 10})]
