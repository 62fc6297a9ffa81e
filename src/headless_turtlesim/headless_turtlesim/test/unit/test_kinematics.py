"""Unit tests of the ROS-free kinematics against steps worked out by hand from turtlesim's code."""
import math

import numpy as np
import pytest

from headless_turtlesim.kinematics import (CENTER, DT, PI, WALL_WARNING, WORLD, Swarm, unicycle_step,
                                           normalize_angle, valid)


def one(x=CENTER, y=CENTER, theta=0.0, now=0.0):
    s = Swarm()
    s.add(x, y, theta, now)
    return s


def test_world_constants():
    assert WORLD == pytest.approx(11.088889122009277, abs=1e-12)
    assert CENTER == pytest.approx(5.544444561, abs=1e-9)
    assert DT == 0.016
    assert WALL_WARNING % (20.0, 8.088889) == \
        'Oh no! I hit the wall! (Clamping from [x=20.000000, y=8.088889])'


def test_straight_step():
    s = one()
    s.command(0, 1.0, 0.0, 0.0, now=0.0)
    assert s.step(now=0.016) == []
    x, y, th, lin, ang = s.pose(0)
    assert x == pytest.approx(5.544444561 + 0.016, abs=1e-9)
    assert y == pytest.approx(5.544444561, abs=1e-9)
    assert (th, lin, ang) == (0.0, 1.0, 0.0)


def test_heading_first_then_position():
    s = one()
    s.command(0, 1.0, 0.0, 0.5, now=0.0)
    s.step(now=0.016)
    x, y, th, _, ang = s.pose(0)
    # theta = 0.5*0.016 = 0.008, and the move uses the new heading
    assert th == pytest.approx(0.008, abs=1e-12)
    assert x == pytest.approx(5.544444561 + math.cos(0.008) * 0.016, abs=1e-9)
    assert y == pytest.approx(5.544444561 + math.sin(0.008) * 0.016, abs=1e-9)
    assert ang == 0.5


def test_holonomic_linear_y():
    s = one(theta=PI / 2)
    s.command(0, 0.0, 1.0, 0.0, now=0.0)
    s.step(now=0.016)
    x, y, _, lin, _ = s.pose(0)
    assert x == pytest.approx(CENTER - 0.016, abs=1e-9)
    assert y == pytest.approx(CENTER, abs=1e-9)
    s.command(0, 3.0, 4.0, 0.0, now=0.016)
    s.step(now=0.032)
    assert s.pose(0)[3] == 5.0


def test_linear_velocity_is_never_negative():
    s = one()
    s.command(0, -2.0, 0.0, -1.0, now=0.0)
    s.step(now=0.016)
    _, _, _, lin, ang = s.pose(0)
    assert lin == 2.0 and ang == -1.0


@pytest.mark.parametrize('theta, expected', [
    (0.0, 0.0), (3.2, 3.2 - 2 * 3.14159265), (-3.2, -3.2 + 2 * 3.14159265),
    (PI, -PI), (-PI, -PI), (7.0, 7.0 - 2 * 3.14159265)])
def test_normalize_range(theta, expected):
    assert normalize_angle(theta) == pytest.approx(expected, abs=1e-12)
    assert -PI <= normalize_angle(theta) < PI


def test_timeout_is_strictly_more_than_one_second():
    s = one()
    s.command(0, 1.0, 0.0, 0.0, now=10.0)
    s.step(now=11.0)
    assert s.pose(0)[3] == 1.0
    s.step(now=11.0001)
    x_before = s.pose(0)[0]
    assert s.pose(0)[3] == 0.0
    s.step(now=11.1)
    assert s.pose(0)[0] == x_before


def test_right_wall_clamp_reports_qt_coords():
    s = one(x=11.08, y=3.0)
    s.command(0, 1.0, 0.0, 0.0, now=0.0)
    hits = s.step(now=0.016)
    assert len(hits) == 1
    i, x, yq = hits[0]
    assert i == 0 and x == pytest.approx(11.096) and yq == pytest.approx(WORLD - 3.0)
    assert s.pose(0)[0] == WORLD


def test_a_larger_world_moves_the_walls_and_keeps_world_coordinates():
    """Swarm(world): the ROS-free model's larger worlds (bench/safety.py's circle50)."""
    s = Swarm(world=2 * WORLD)
    s.add(11.08, 3.0, 0.0, 0.0)
    s.command(0, 1.0, 0.0, 0.0, now=0.0)
    assert s.step(now=0.016) == []                          # turtlesim's wall is no wall here
    assert s.pose(0)[:2] == pytest.approx((11.096, 3.0))    # y counts up from the bottom as before
    s.teleport_absolute(0, 22.17, 30.0, 0.0)                # above the world: pulled down to its top
    assert s.poses()[0][:2] == pytest.approx((22.17, 2 * WORLD))
    (i, x, yq), = s.step(now=0.032)
    assert i == 0 and x == pytest.approx(22.186) and s.pose(0)[0] == 2 * WORLD


def test_bottom_wall_prints_y_in_qt_coords():
    s = one(x=3.0, y=0.005, theta=-PI / 2)
    s.command(0, 1.0, 0.0, 0.0, now=0.0)
    (_, _, yq), = s.step(now=0.016)
    assert yq == pytest.approx(WORLD + 0.011, abs=1e-6)    # ~11.099889, as turtlesim prints
    assert s.pose(0)[1] == pytest.approx(0.0, abs=1e-12)


def test_spawn_outside_is_clamped_on_first_step():
    s = one(x=-1.0, y=20.0)
    hits = s.step(now=0.016)
    assert hits and s.pose(0)[:2] == (0.0, WORLD)


def test_teleport_absolute_above_world_is_silently_pulled_down():
    s = one()
    s.teleport_absolute(0, 2.0, 50.0, 1.0)
    assert s.step(now=0.016) == []
    x, y, th, _, _ = s.pose(0)
    assert (x, y, th) == (2.0, WORLD, 1.0)


def test_teleport_relative_turns_then_moves():
    s = one(x=2.0, y=2.0)
    s.teleport_relative(0, 1.0, PI / 2)
    s.step(now=0.016)
    x, y, th, _, _ = s.pose(0)
    assert x == pytest.approx(2.0, abs=1e-8) and y == pytest.approx(3.0, abs=1e-9)
    assert th == pytest.approx(PI / 2)


def test_vectorised_over_turtles_and_remove():
    s = Swarm()
    for k in range(3):
        s.add(1.0 + k, 1.0, 0.0, 0.0)
    s.command(1, 1.0, 0.0, 0.0, 0.0)
    s.step(now=0.016)
    xs = [p[0] for p in s.poses()]
    assert xs == pytest.approx([1.0, 2.016, 3.0])
    s.remove(0)
    assert len(s) == 2 and s.pose(0)[0] == pytest.approx(2.016)


def test_steps_hand_worked():
    """Three steps of v = 1 m/s, w = 0.5 rad/s from the centre, heading 0: turtlesim turns
    first, then moves along the new heading (theta_k = 0.008 k, x += 0.016 cos theta_k)."""
    s = one()
    s.command(0, 1.0, 0.0, 0.5, now=0.0)
    for k in (1, 2, 3):
        s.step(now=k * DT)
    x, y, theta, lin, ang = s.pose(0)
    assert theta == pytest.approx(0.024, abs=1e-15)
    assert x == pytest.approx(CENTER + 0.016 * (math.cos(0.008) + math.cos(0.016) + math.cos(0.024)), abs=1e-12)
    assert y == pytest.approx(CENTER + 0.016 * (math.sin(0.008) + math.sin(0.016) + math.sin(0.024)), abs=1e-12)
    assert (lin, ang) == (1.0, 0.5)


def test_lateral_velocity_and_timeout_hand_worked():
    """linear.y moves the turtle sideways (to its left); a command older than 1 s stops it."""
    s = one(theta=PI / 2)                       # facing +y: its left is -x
    s.command(0, 0.0, 2.0, 0.0, now=0.0)
    s.step(now=DT)
    x, y, _, lin, _ = s.pose(0)
    assert x == pytest.approx(CENTER - 2.0 * DT, abs=1e-9) and y == pytest.approx(CENTER, abs=1e-7)
    assert lin == 2.0
    s.step(now=1.0)                             # exactly 1 s old: still acting
    s.step(now=1.0 + DT)                        # older: stopped, and the turtle stays
    x2, y2, _, lin2, _ = s.pose(0)
    assert x2 == pytest.approx(CENTER - 4.0 * DT, abs=1e-9) and lin2 == 0.0


@pytest.mark.parametrize('v, ok', [(1.0, True), (-1e6, True), (float('nan'), False),
                                   (float('inf'), False), (1e30, False), ('x', False), (None, False)])
def test_valid(v, ok):
    assert valid(0.0, v) is ok


def test_big_angular_velocity_stays_in_range():
    s = one()
    s.command(0, 0.0, 0.0, 1e6, 0.0)
    for k in range(10):
        s.step(now=(k + 1) * DT)
        assert -PI <= s.pose(0)[2] < PI
    assert np.isfinite(s.theta).all()


def test_unicycle_step_is_the_swarm_step():
    """The scalar step of the ROS-free models is the simulator's, to the last bit."""
    rng = np.random.default_rng(7)
    for _ in range(200):
        x, y = rng.uniform(2, 9, 2)
        theta, v, w = rng.uniform(-math.pi, math.pi), rng.uniform(-2, 2), rng.uniform(-3, 3)
        sw = Swarm()
        sw.add(x, y, theta, 0.0)
        sw.command(0, v, 0.0, w, 0.0)
        sw.step(0.0)
        got = unicycle_step(x, y, theta, v, w)
        assert got == pytest.approx(sw.pose(0)[:3], abs=1e-12)
