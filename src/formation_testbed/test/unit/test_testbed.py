"""Unit tests of the testbed's models: the lossy link, the spawn placement, the series' geometry."""
import numpy as np
import pytest

from formation_testbed.lossy_link import LossyLink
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
