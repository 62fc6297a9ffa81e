"""Unit tests of the testbed's models: the lossy link, the spawn placement, the series' geometry."""
import numpy as np
import pytest

from formation_testbed.lossy_link import LossyLink, LossyRelay
from formation_testbed.placement import spawn_poses
from formation_testbed.series import drive_away_target, top_left_slot
from headless_turtlesim.kinematics import WORLD


def test_lossy_link_drops_the_asked_fraction_and_bounds_the_lag():
    link = LossyLink(0.2, 0.3, seed=4)
    releases = []
    for k in range(20000):
        now = k * 0.016
        r = link.admit(now)
        if r is not None:
            assert now <= r <= max(now + 0.3, releases[-1] if releases else now)
            releases.append(r)
    assert link.dropped / link.sent == pytest.approx(0.2, abs=0.01)
    assert releases == sorted(releases)            # in order, as over TCP


def test_lossy_link_is_seeded_and_refuses_bad_values():
    a, b = LossyLink(0.5, 0.1, seed=1), LossyLink(0.5, 0.1, seed=1)
    assert [a.admit(t) for t in range(50)] == [b.admit(t) for t in range(50)]
    for drop, delay in [(1.0, 0.1), (-0.1, 0.1), (0.2, -1.0), (0.2, float('inf'))]:
        with pytest.raises(ValueError):
            LossyLink(drop, delay)


def test_lossy_relay_publishes_only_what_the_link_delivers():
    """What leaves the relay node (LossyRelay: the subscriber's callback in, the loop that
    publishes out, driven here with a fake clock, sleep and publisher; a pose every 16 ms) is
    what comes in less the lost ones: ~80 % at drop 0.2, in order, each at its release time,
    within max_delay of its arrival. (LossyLink's own counter alone would not see a link that
    counts a drop and delivers the message anyway.)"""
    relay = LossyRelay(LossyLink(0.2, 0.3, seed=4))
    n, clock, arrived, out = 5000, [0.0], {}, []

    def arrive(until):
        """Offers every message that arrives by ``until``, each at its arrival time."""
        k = len(arrived)
        while k < n and k * 0.016 <= until:
            clock[0] = arrived[k] = k * 0.016
            relay.offer(k, clock[0])
            k += 1

    def running():
        while not relay.queue and len(arrived) < n:
            arrive(len(arrived) * 0.016)        # nothing queued: the clock jumps to the next arrival
        return bool(relay.queue)

    def sleep(dt):
        target = clock[0] + max(dt, 0.0)
        arrive(target)
        clock[0] = target
        return True
    relay.run(lambda msg: out.append((msg, clock[0])), lambda: clock[0], sleep, running)
    assert len(arrived) == relay.link.sent == n
    got = [msg for msg, _ in out]
    assert len(got) == n - relay.link.dropped, 'published %d of %d, the link dropped %d' % (
        len(got), n, relay.link.dropped)
    assert len(got) / n == pytest.approx(0.8, abs=0.02)
    assert got == sorted(set(got))                      # in order, none twice
    assert all(arrived[msg] <= t <= arrived[msg] + 0.3 for msg, t in out)


def test_lossy_relay_stops_at_shutdown():
    """sleep() says shutdown (rospy's ROSInterruptException in the node): the message it waited
    for is not published, nor any after it."""
    relay = LossyRelay(LossyLink(0.0, 0.1, seed=1))
    for k in range(3):
        relay.offer(k, 0.0)
    out = []
    relay.run(out.append, lambda: 0.0, lambda dt: not out, lambda: True)
    assert out == [0]


def test_spawn_poses_are_seeded_inside_and_apart():
    p = spawn_poses(8, seed=3)
    assert p == spawn_poses(8, seed=3) and p != spawn_poses(8, seed=4)
    xy = np.array([q[:2] for q in p])
    assert ((xy >= 1.0) & (xy <= WORLD - 1.0)).all()
    d = np.hypot(*(xy[:, None, :] - xy[None, :, :]).transpose(2, 0, 1))
    assert d[np.triu_indices(8, 1)].min() >= 1.0


def test_top_left_slot_of_the_report_square_is_turtle1():
    assert top_left_slot([[0, 0], [0, 3], [3, 3], [3, 0]]) == 1


def test_drive_away_stays_inside_the_world():
    t = drive_away_target([1.5, 9.5], [3.0, 8.0], 3.0)
    assert 1.0 <= t[0] <= WORLD - 1.0 and 1.0 <= t[1] <= WORLD - 1.0
    assert np.hypot(*(t - [1.5, 9.5])) == pytest.approx(3.0)
    t = drive_away_target([5.0, 5.0], [4.0, 5.0], 3.0)     # straight away from the centroid: +x
    assert t == pytest.approx([8.0, 5.0])
