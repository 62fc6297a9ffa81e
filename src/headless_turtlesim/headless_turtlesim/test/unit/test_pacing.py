"""headless_turtlesim.pacing: which steps a paced simulator may take, and when it stops waiting."""
import math
import threading
import time

import pytest

from headless_turtlesim.kinematics import DT
from headless_turtlesim.pacing import STEP_NS, Pacer, Pipeline, lead_steps, publish_due, publish_every_ns


class FakeClock:
    def __init__(self):
        self.t = 0.0

    def __call__(self):
        return self.t


def test_lead_is_the_control_period_in_whole_steps():
    assert lead_steps(0.05, DT) == 4        # 20 Hz controllers: 3.125 steps, rounded up
    assert lead_steps(0.1, DT) == 7         # 10 Hz
    assert lead_steps(0.048, DT) == 3       # exactly 3 steps (no float rounding up to 4)
    assert lead_steps(0.001, DT) == 1


def test_no_command_no_wait():
    p = Pacer(0.05, DT, 1.0)
    assert p.may_step(0) and p.may_step(10 ** 9)
    assert p.wait(5, lambda k: True, threading.Event()) == []


def test_a_command_allows_lead_steps_then_blocks():
    p = Pacer(0.05, DT, 1.0)
    p.commanded('a', 10)
    assert [p.blockers(s) for s in (10, 13, 14)] == [[], [], ['a']]
    p.commanded('a', 14)
    assert p.blockers(17) == [] and p.blockers(18) == ['a']


def test_the_slowest_driven_turtle_sets_the_limit_even_when_it_comes_late():
    p = Pacer(0.05, DT, 1.0)
    p.commanded('a', 100)
    assert p.wait(100, lambda k: True, threading.Event()) == []   # caches the floor
    p.commanded('b', 90)               # a turtle whose first command came while we were at 90
    assert p.may_step(93) and not p.may_step(94)
    assert p.blockers(94) == ['b']


def test_wait_returns_when_the_command_arrives():
    p = Pacer(0.05, DT, 5.0, creep=None)
    p.commanded('a', 0)
    stop = threading.Event()
    out = {}

    def waiter():
        t0 = time.monotonic()
        out['released'] = p.wait(4, lambda k: True, stop)
        out['waited'] = time.monotonic() - t0
    th = threading.Thread(target=waiter)
    th.start()
    time.sleep(0.3)
    assert th.is_alive(), 'it did not wait for the command'
    p.commanded('a', 4)
    th.join(2.0)
    assert not th.is_alive()
    assert out['released'] == []
    assert 0.25 < out['waited'] < 2.0


def test_disconnected_release_then_other_blocker_keeps_waiting():
    p = Pacer(0.05, DT, 100.0, creep=None)
    p.commanded('a', 0)
    p.commanded('b', 0)
    stop = threading.Event()
    out = {}
    th = threading.Thread(target=lambda: out.setdefault('r', p.wait(4, lambda k: k != 'a', stop, poll=0.05)))
    th.start()
    time.sleep(0.3)
    assert th.is_alive(), 'b (still connected, no timeout) should keep it waiting'
    assert p.driven() == ['b']
    p.commanded('b', 4)
    th.join(2.0)
    assert out['r'] == [('a', 'disconnected')]


def test_a_silent_driver_is_released_after_the_wall_timeout():
    clock = FakeClock()
    p = Pacer(0.05, DT, 1.0, creep=None, clock=clock)
    p.commanded('a', 0)
    stop = threading.Event()
    out = {}
    th = threading.Thread(target=lambda: out.setdefault('r', p.wait(4, lambda k: True, stop, poll=0.02)))
    th.start()
    time.sleep(0.2)
    assert th.is_alive()
    clock.t = 0.9
    time.sleep(0.1)
    assert th.is_alive(), 'released before the timeout'
    clock.t = 1.01
    th.join(2.0)
    assert not th.is_alive()
    assert out['r'] == [('a', 'timeout')]
    assert p.blockers(10 ** 6) == []
    p.commanded('a', 50)                      # its next command makes it driven again
    assert p.blockers(54) == ['a']


def test_stop_ends_the_wait_and_work_runs():
    p = Pacer(0.05, DT, 100.0, creep=None)
    p.commanded('a', 0)
    stop = threading.Event()
    calls = []
    th = threading.Thread(target=lambda: p.wait(4, lambda k: True, stop, work=lambda: calls.append(1)))
    th.start()
    time.sleep(0.2)
    p.wake()
    time.sleep(0.1)
    stop.set()
    p.wake()
    th.join(2.0)
    assert not th.is_alive()
    assert len(calls) >= 2, 'work did not run when woken'


def test_forget_removes_a_killed_turtle():
    p = Pacer(0.05, DT, 100.0, creep=None)
    p.commanded('a', 0)
    p.forget('a')
    assert p.wait(4, lambda k: True, threading.Event()) == []
    assert p.blockers(10 ** 6) == [] and p.may_step(10 ** 6)


@pytest.mark.parametrize('period', [0.05, 0.1, 0.033])
def test_a_controller_on_a_ros_rate_never_stalls(period):
    """Model of a rospy.Rate driver against the paced step loop: the driver wakes at the first
    step >= its next tick and its command arrives then; the simulator never has to wait for
    a command that would only come after a step it is not allowed to take."""
    p = Pacer(period, DT, 100.0)
    last_tick = 0.0
    p.commanded('c', 0)
    for step in range(1, 2000):
        if p.blockers(step - 1):
            pytest.fail('stalled at step %d waiting for a driver that wakes only later' % step)
        now = step * DT
        if now >= last_tick + period - 1e-12:      # rospy.Rate: previous tick + period
            last_tick += period
            p.commanded('c', step)


def test_a_long_wait_lets_one_step_through_at_a_time():
    """A driver whose Rate overslept the limit is reached by creeping: each wait of `creep`
    wall seconds lets one step through; the limit stays, so the next step waits again, and the
    total wait still counts toward the release timeout."""
    clock = FakeClock()
    p = Pacer(0.05, DT, 1.0, creep=0.02, clock=clock)
    p.commanded('a', 0)
    stop = threading.Event()
    out = {}
    th = threading.Thread(target=lambda: out.setdefault('r', p.wait(4, lambda k: True, stop, poll=0.005)))
    th.start()
    time.sleep(0.1)
    assert th.is_alive(), 'it let a step through before creep had passed'
    clock.t = 0.021
    th.join(2.0)
    assert not th.is_alive() and out['r'] == [] and p.crept == 1
    assert p.blockers(5) == ['a']                 # still driven: the next step waits again
    clock.t = 1.5                                 # more than the timeout since it first blocked
    assert p.wait(5, lambda k: True, stop) == [('a', 'timeout')]


def test_publish_due_is_every_step_by_default_and_the_first_step_of_each_period_otherwise():
    assert all(publish_due(s, 0) for s in range(1, 100))
    every = publish_every_ns(0.05)
    assert every == 50000000
    due = [s for s in range(1, 40) if publish_due(s, every)]
    # the first step at or after 0.05, 0.10, ... s: exactly the steps where a 20 Hz TickRate ticks
    assert due == [1, 4, 7, 10, 13, 16, 19, 22, 25, 29, 32, 35, 38]
    assert due[1:] == [math.ceil(round(k * 0.05 / DT, 9)) for k in range(1, 13)]
    # integer arithmetic: exact after 10**8 steps (18.5 simulated days) as at the start
    big = 10 ** 8 * 5   # 8e6 s, a multiple of 0.05 s, at step 5e8
    assert publish_due(big, every) and not publish_due(big + 1, every)


def test_ever_holds_the_turtles_that_have_had_a_command_until_forgotten():
    """What ~undriven_real_time_factor counts (step_loop): a turtle released by the timeout has
    had a command all the same; a killed one is forgotten."""
    p = Pacer(0.05, DT, timeout=0.01)
    assert p.ever == set()
    p.commanded('a', 0)
    p.commanded('b', 0)
    p.wait(10, lambda k: True, threading.Event(), poll=0.001)   # both released by the timeout
    assert p.driven() == [] and p.ever == {'a', 'b'}
    p.forget('a')
    assert p.ever == {'b'}


# -- Pipeline (~pipelined) -----------------------------------------------------------------------

def test_a_pipelined_command_acts_delay_steps_after_its_tick_and_allows_delay_plus_gap():
    pl = Pipeline(0.05, DT)
    assert (pl.delay, pl.gap) == (4, 3)
    assert pl.tick_step(10 * STEP_NS) == 10 and pl.tick_step(10 * STEP_NS - 1) == 10   # a float's stamp
    assert pl.tick_step(10 * STEP_NS + 1) == 10 and pl.tick_step(10 * STEP_NS + 5000) == 11
    assert pl.tick_step(int(0.05e9)) == 4            # a timer's tick at 50 ms: the step it fires at
    assert pl.tick_step(0) is None                  # an unstamped batch: acts when it comes
    assert pl.add('a', (0.5, 0.0, 0.1), 10, 11) == 17
    assert pl.due(13) == []
    assert pl.due(14) == [('a', (0.5, 0.0, 0.1))]
    assert pl.due(14) == [] and pl.late == 0


def test_pipelined_commands_come_due_in_tick_order_and_a_killed_turtle_loses_its_own():
    pl = Pipeline(0.05, DT)
    pl.add('a', (2.0, 0.0, 0.0), 13, 14)             # a later tick's, arriving first
    pl.add('a', (1.0, 0.0, 0.0), 10, 14)
    pl.add('b', (3.0, 0.0, 0.0), 10, 14)
    pl.forget('b')
    assert pl.due(20) == [('a', (1.0, 0.0, 0.0)), ('a', (2.0, 0.0, 0.0))]   # the later one wins
    pl.add('a', (4.0, 0.0, 0.0), 10, 30)
    assert pl.late == 1                              # came after its step (a stall): acts at once


def run_pipelined(delays, period=0.05):
    """The paced step loop with a pipelined driver that ticks at the first step of each period
    and whose commands come ``delays[k]`` steps later (in tick order) if the simulator gets that
    far, else when it waits for them; returns {tick step: the step its command acted in} of the ticks after the
    first command came (before it nothing paces the simulator: a team being spawned), and the
    times it waited."""
    p, pl = Pacer(period, DT, 100.0), Pipeline(period, DT)
    every = publish_every_ns(period)
    pending, acted, waits, k, first = [], {}, 0, 0, None
    step = 0
    for _ in range(3000):
        while not p.may_step(step) and p.blockers(step):
            if not pending:
                pytest.fail('stalled at step %d for a tick it has not shown' % step)
            tick = pending.pop(0)[1]                 # the simulator waits: the command comes
            p.commanded_until('c', pl.add('c', tick, tick, step))
            waits += 1
        for _, cmd in pl.due(step):
            acted[cmd] = step + 1                    # takes effect in the step after ``step``
        step += 1
        for arrive, tick in [x for x in pending if x[0] <= step]:
            pending.remove((arrive, tick))
            p.commanded_until('c', pl.add('c', tick, tick, step))
            first = step if first is None else first
        if publish_due(step, every):                 # the poses go out; the driver ticks on them
            # in tick order, as one publisher's messages on one connection come
            arrive = max([step + delays[k % len(delays)]] + [a for a, _ in pending[-1:]])
            pending.append((arrive, step))
            k += 1
    return {t: s for t, s in acted.items() if t > first}, waits


@pytest.mark.parametrize('delays', [[0], [1], [3], [9], [0, 5, 1, 7, 2], [2, 0, 0, 6]])
def test_pipelined_commands_act_at_the_same_steps_whenever_they_come(delays):
    acted, waits = run_pipelined(delays)
    reference, _ = run_pipelined([0])
    common = sorted(set(acted) & set(reference))
    assert len(common) > 100
    assert all(acted[t] == reference[t] == t + Pipeline(0.05, DT).delay + 1 for t in common)
    if min(delays) >= 1 + Pipeline(0.05, DT).delay:
        assert waits > 0                             # it waited instead of running past them
