"""formation_common.tick.EventTicks and wait_for_time (rospy's time set by hand, no master): a
round of ticks on the message that completes each period, at the steps a TickRate ticks at."""
import threading

import pytest
import rospy
import rospy.rostime

from formation_common.tick import EventTicks, wait_for_time

STEP_NS = 16000000     # turtlesim's step


class Node:
    def __init__(self, log, name):
        self.log, self.name = log, name

    def tick(self):
        self.log.append((self.name, 'tick'))

    def time_jumped(self):
        self.log.append((self.name, 'jumped'))


class Around:
    def __init__(self, log):
        self.log = log

    def begin(self, stamp=None):
        self.log.append('begin' if stamp is None else ('begin', stamp.to_nsec()))

    def end(self):
        self.log.append('end')


def stamp(step):
    ns = step * STEP_NS
    return rospy.Time(ns // 1000000000, ns % 1000000000)


def ticked_steps(steps, rate=20.0):
    log = []
    ticks = EventTicks([Node(log, 'a')], rate)
    return [k for k in steps if ticks.on_message(stamp(k))]


def test_a_message_every_step_ticks_at_the_first_step_of_each_period():
    # 20 Hz, 16 ms steps: the multiples of 50 ms fall at or just before steps 0, 4, 7, 10, 13, 16, 19, 22, 25
    assert ticked_steps(range(26)) == [0, 4, 7, 10, 13, 16, 19, 22, 25]


def test_a_message_once_a_period_ticks_at_each():
    # what the simulator's team_poses_rate 20 publishes: the first step at or after each multiple
    steps = [0, 4, 7, 10, 13, 16, 19, 22, 25]
    assert ticked_steps(steps) == steps


def test_a_slower_stream_ticks_at_each_message_and_says_so():
    log = []
    ticks = EventTicks([Node(log, 'a')], 20.0)
    for k in (0, 7, 13):                 # 10 Hz team_poses
        assert ticks.on_message(stamp(k))
    assert not ticks.take_slower()       # two gaps: a start, a pause
    assert ticks.on_message(stamp(19))
    assert ticks.take_slower()
    assert not ticks.take_slower()       # taken: said once, until three gaps come again


def test_one_gap_is_no_slower_stream():
    log = []
    ticks = EventTicks([Node(log, 'a')], 20.0)
    for k in (0, 4, 20, 22, 23, 26, 29, 32, 35, 38, 41):
        ticks.on_message(stamp(k))
    assert not ticks.take_slower()


def test_every_node_of_the_round_ticks_inside_around():
    log = []
    ticks = EventTicks([Node(log, 'a'), Node(log, 'b')], 20.0, Around(log))
    ticks.on_message(stamp(3))
    assert log == [('begin', 3 * STEP_NS), ('a', 'tick'), ('b', 'tick'), 'end']   # the round's stamp: the message's


def test_a_stamp_going_back_drops_what_the_nodes_stored_and_ticks_afresh():
    log = []
    ticks = EventTicks([Node(log, 'a')], 20.0)
    ticks.on_message(stamp(100))
    ticks.on_message(stamp(101))          # inside the period: no tick
    assert log == [('a', 'tick')]
    assert ticks.on_message(stamp(2))     # a restarted simulator
    assert log == [('a', 'tick'), ('a', 'jumped'), ('a', 'tick')]
    assert not ticks.take_slower()


@pytest.fixture
def sim_clock():
    saved = rospy.rostime._rostime_current, rospy.rostime._rostime_initialized
    rospy.rostime.set_rostime_initialized(True)
    rospy.rostime._set_rostime(rospy.Time(0))
    yield lambda t: rospy.rostime._set_rostime(t)
    rospy.rostime._rostime_current, rospy.rostime._rostime_initialized = saved


def test_wait_for_time_returns_when_the_clock_comes(sim_clock):
    setter = threading.Timer(0.05, sim_clock, args=(stamp(4),))
    setter.start()
    try:
        assert wait_for_time(stamp(4), 5.0)
    finally:
        setter.cancel()
    assert rospy.rostime.get_rostime() == stamp(4)
    assert wait_for_time(stamp(3), 0.0)       # already past: at once


def test_wait_for_time_gives_up_after_its_timeout(sim_clock):
    sim_clock(stamp(3))
    assert not wait_for_time(stamp(4), 0.1)


def test_prepare_runs_before_each_round_and_now_is_the_rounds_stamp():
    """EventTicks' ``prepare`` (robot_nodes' goal lockstep) runs before each round only, with its
    stamp, and during the round ``now()`` is that stamp, however far ROS time has run."""
    log = []

    class Clocked:
        def tick(self):
            log.append(('tick', ticks.now()))

    ticks = EventTicks([Clocked()], 20.0, prepare=lambda stamp: log.append(('prepare', stamp.to_nsec())))
    for k in (4, 5, 7):          # 64 ms ticks; 80 ms is inside the period; 112 ms ticks
        ticks.on_message(rospy.Time(0, k * STEP_NS))
    assert log == [('prepare', 4 * STEP_NS), ('tick', 0.064), ('prepare', 7 * STEP_NS), ('tick', 0.112)]
    assert ticks.stamp is None   # between rounds, now() is ROS time's


def test_crossings_of_a_period_over_a_stream_of_stamps():
    """Crossings: a stamp crossing a multiple of the period since the one before it; the first
    stamp (and the first after one that went back) is none, so two readers that started at
    different stamps agree from the first crossing both saw."""
    from formation_common.tick import Crossings
    rounds = [k * STEP_NS for k in (4, 7, 10, 13, 16, 19, 22, 25, 29)]   # 20 Hz rounds of 16 ms steps
    a, b = Crossings(100000000), Crossings(100000000)
    got_a = [ns for ns in rounds if a.step(ns)]
    got_b = [ns for ns in rounds[2:] if b.step(ns)]           # a reader that came two rounds later
    assert got_a == [7 * STEP_NS, 13 * STEP_NS, 19 * STEP_NS, 25 * STEP_NS]   # 112, 208, 304, 400 ms
    assert got_b == got_a[1:]
    assert not a.step(3 * STEP_NS)                           # back: none, then on from there
    assert a.step(7 * STEP_NS)
    with pytest.raises(ValueError):
        Crossings(0)
