"""Unit tests of the path image: background, pens, the pixel colour_sensor reads, turtles in snapshots."""
import numpy as np

from headless_turtlesim.kinematics import METER, WORLD
from headless_turtlesim.raster import DEFAULT_BACKGROUND, DEFAULT_PEN, TURTLE_COLOR, Canvas, to_pixel


def test_background_and_pixel():
    c = Canvas()
    assert c.image.shape == (500, 500, 3)
    assert c.pixel(5.0, 5.0) == DEFAULT_BACKGROUND
    c.clear((1, 2, 3))
    assert c.pixel(WORLD, WORLD) == (1, 2, 3)      # the far corner is pixel 499, inside
    assert c.pixel(-1.0, 0.0) == (0, 0, 0)


def test_to_pixel_rounds_like_qt():
    assert to_pixel(1.0, 1.0) == (45, 45)
    assert to_pixel(1.0 + 0.5 / METER, 1.0 + 0.49 / METER) == (46, 45)
    assert to_pixel(WORLD, 0.0) == (499, 0)


def test_line_width_three_covers_neighbours():
    c = Canvas()
    c.line(1.0, 1.0, 2.0, 1.0, 3, DEFAULT_PEN)
    for px in range(45, 91):
        for py in (44, 45, 46):
            assert tuple(c.image[py, px]) == DEFAULT_PEN
    assert tuple(c.image[48, 60]) == DEFAULT_BACKGROUND
    assert c.pixel(1.5, 1.0) == DEFAULT_PEN


def test_line_width_one_is_thin():
    c = Canvas()
    c.line(1.0, 1.0, 1.0, 2.0, 1, (255, 0, 0))
    assert tuple(c.image[60, 45]) == (255, 0, 0)
    assert tuple(c.image[60, 46]) == DEFAULT_BACKGROUND


def test_line_skips_an_already_stamped_start_and_returns_end():
    c = Canvas()
    end = c.line(1.0, 1.0, 1.0 + 0.2 / METER, 1.0, 3, (9, 9, 9))
    assert end == (45, 45)
    c.image[45, 45] = (0, 0, 0)
    assert c.line(1.0, 1.0, 1.0, 1.0, 3, (9, 9, 9), skip=end) == end
    assert tuple(c.image[45, 45]) == (0, 0, 0)


def test_line_at_the_edge_does_not_raise():
    c = Canvas()
    c.line(0.0, 0.0, WORLD, WORLD, 10, (7, 7, 7))
    assert tuple(c.image[0, 0]) == (7, 7, 7) and tuple(c.image[499, 499]) == (7, 7, 7)


def test_with_turtles_draws_a_copy():
    c = Canvas()
    img = c.with_turtles([(5.0, 5.0, 0.0)])
    assert (c.image == np.array(DEFAULT_BACKGROUND, dtype=np.uint8)).all()
    assert tuple(img[225, 227]) == TURTLE_COLOR          # just ahead of the centre, on the heading
    assert tuple(img[225, 200]) == DEFAULT_BACKGROUND


def test_many_small_steps_leave_a_continuous_trail():
    c = Canvas()
    last, x = None, 1.0
    for _ in range(100):        # 0.016 m per tick at 1 m/s, 0.72 px, diagonally
        last = c.line(x, x, x + 0.016, x + 0.016, 1, (5, 5, 5), skip=last)
        x += 0.016
    for px in range(46, 45 + 72):
        assert tuple(c.image[px, px]) == (5, 5, 5)
