"""Unit tests of the ROS-free pose conversion."""
import math

import pytest
from hypothesis import given, strategies as st

from formation_common.geometry import quaternion_yaw   # the one quaternion -> yaw
from pose_conv.conversion import (child_frame_from_namespace, is_finite_pose, turtle_pose_to_pose3d,
                                  yaw_to_quaternion)

finite = st.floats(allow_nan=False, allow_infinity=False, min_value=-1e6, max_value=1e6)


def test_known_yaws():
    assert yaw_to_quaternion(0.0) == pytest.approx((0, 0, 0, 1))
    assert yaw_to_quaternion(math.pi / 2) == pytest.approx((0, 0, math.sqrt(.5), math.sqrt(.5)))
    qx, qy, qz, qw = yaw_to_quaternion(math.pi)
    assert (qx, qy, abs(qz), qw) == pytest.approx((0, 0, 1, 0), abs=1e-12)


@given(finite)
def test_quaternion_is_unit_and_round_trips(yaw):
    q = yaw_to_quaternion(yaw)
    assert math.fsum(c * c for c in q) == pytest.approx(1.0)
    assert q[3] >= 0.0
    back = quaternion_yaw(*q)
    assert math.remainder(back - yaw, 2 * math.pi) == pytest.approx(0.0, abs=1e-6)


R = math.sqrt(0.5)


@pytest.mark.parametrize('theta, q', [
    (0.0, (0, 0, 0, 1)),
    (math.pi / 2, (0, 0, R, R)),
    (-math.pi / 2, (0, 0, -R, R)),
    (math.pi / 3, (0, 0, 0.5, math.sqrt(3) / 2)),
    (3 * math.pi / 2, (0, 0, -R, R)),            # = -pi/2, with w >= 0
    (2 * math.pi + 0.5, (0, 0, math.sin(0.25), math.cos(0.25))),
])
def test_pose3d_hand_worked(theta, q):
    (px, py, pz), got = turtle_pose_to_pose3d(1.5, -2.25, theta)
    assert (px, py, pz) == (1.5, -2.25, 0.0)
    assert got == pytest.approx(q, abs=1e-12)


@given(finite, finite, finite)
def test_pose3d_rotates_by_theta(x, y, theta):
    (px, py, pz), (qx, qy, qz, qw) = turtle_pose_to_pose3d(x, y, theta)
    assert (px, py, pz) == (x, y, 0.0)
    # the rotation of (0, 0, qz, qw) about +z takes the x axis to (qw^2 - qz^2, 2 qw qz)
    assert (qx, qy) == (0.0, 0.0) and qw >= 0.0
    assert qw * qw - qz * qz == pytest.approx(math.cos(theta), abs=1e-9)
    assert 2 * qw * qz == pytest.approx(math.sin(theta), abs=1e-9)


@pytest.mark.parametrize('bad', [float('nan'), float('inf'), -float('inf')])
def test_non_finite_rejected(bad):
    for pose in ((bad, 1.0, 0.0), (1.0, bad, 0.0), (1.0, 1.0, bad)):
        assert not is_finite_pose(*pose)
        with pytest.raises(ValueError):
            turtle_pose_to_pose3d(*pose)


def test_child_frame():
    assert child_frame_from_namespace('/turtle2/') == 'turtle2/base_link'
    assert child_frame_from_namespace('/') == 'base_link'
    assert child_frame_from_namespace('/a/b/') == 'a/b/base_link'
