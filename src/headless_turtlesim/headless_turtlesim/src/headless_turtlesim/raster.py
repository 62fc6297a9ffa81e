"""The 500x500 RGB path image that pens draw on and color_sensor reads, with no ROS dependency."""
import math

import numpy as np

from headless_turtlesim.kinematics import METER, PIXELS

DEFAULT_BACKGROUND = (69, 86, 255)
DEFAULT_PEN = (179, 184, 255)
DEFAULT_WIDTH = 3
TURTLE_COLOR = (64, 200, 64)
TURTLE_OUTLINE = (0, 70, 0)


def to_pixel(x, yq):
    """Pixel of a point in metres (Qt coords), rounded like QPointF::toPoint (positions are >= 0)."""
    return int(math.floor(x * METER + 0.5)), int(math.floor(yq * METER + 0.5))


def _stamp(width):
    """The pixels a pen of this width covers around a point (a disc), as rectangles.

    Each rectangle is (dy0, dy1, dx0, dx1), half-open offsets: rows of equal half-width are
    merged, so the default 3 px pen is one 3x3 slice assignment instead of per-pixel indexing.
    """
    if width <= 1:
        return [(0, 1, 0, 1)]
    r2 = (width / 2.0) ** 2 + 1e-9
    n = int(math.ceil(width / 2.0))
    rows = []
    for dy in range(-n, n + 1):
        m = max((dx for dx in range(n + 1) if dx * dx + dy * dy <= r2), default=None)
        if m is not None:
            rows.append((dy, m))
    rects = []
    for dy, m in rows:
        if rects and rects[-1][3] == m + 1 and rects[-1][1] == dy:
            rects[-1] = (rects[-1][0], dy + 1, -m, m + 1)
        else:
            rects.append((dy, dy + 1, -m, m + 1))
    return rects


class Canvas:
    """The path image. Lines are drawn as a row of pen-wide discs: close to Qt, not pixel-exact."""

    def __init__(self, background=DEFAULT_BACKGROUND):
        self.image = np.empty((PIXELS, PIXELS, 3), dtype=np.uint8)
        self._stamps = {}
        self.clear(background)

    def clear(self, rgb):
        """Fill the whole image with one colour."""
        self.image[:, :] = rgb

    def pixel(self, x, yq):
        """(r, g, b) under a point in metres, Qt coords; (0, 0, 0) outside, as QImage::pixel."""
        px, py = to_pixel(x, yq)
        if 0 <= px < PIXELS and 0 <= py < PIXELS:
            r, g, b = self.image[py, px]
            return int(r), int(g), int(b)
        return 0, 0, 0

    def _dot(self, px, py, width, rgb):
        rects = self._stamps.get(width)
        if rects is None:
            rects = self._stamps[width] = _stamp(width)
        img = self.image
        for dy0, dy1, dx0, dx1 in rects:
            y0, y1, x0, x1 = py + dy0, py + dy1, px + dx0, px + dx1
            if y0 < 0:
                y0 = 0
            if x0 < 0:
                x0 = 0
            if y1 > y0 and x1 > x0:          # slicing clips the far edges by itself
                img[y0:y1, x0:x1] = rgb

    def line(self, x0, y0, x1, y1, width, rgb, skip=None):
        """Draw a pen line between two points in metres (Qt coords); return the last pixel stamped.

        skip is a pixel already stamped with this pen (the end of the previous segment): a turtle
        moves under a pixel per tick, so most segments then cost nothing.
        """
        width = max(1, int(width))
        a, b = (x0 * METER, y0 * METER), (x1 * METER, y1 * METER)
        pa = (int(math.floor(a[0] + 0.5)), int(math.floor(a[1] + 0.5)))
        pb = (int(math.floor(b[0] + 0.5)), int(math.floor(b[1] + 0.5)))
        if abs(pa[0] - pb[0]) <= 1 and abs(pa[1] - pb[1]) <= 1:
            # The usual case, a step of under a pixel: the two end stamps leave no gap.
            if pa != skip:
                self._dot(pa[0], pa[1], width, rgb)
            if pb != pa:
                self._dot(pb[0], pb[1], width, rgb)
            return pb
        n = int(math.ceil(math.hypot(b[0] - a[0], b[1] - a[1]) / 0.5))
        if n > 4 * PIXELS:      # a clamped teleport can be long, never longer than the diagonal
            n = 4 * PIXELS
        last = skip
        for k in range(n + 1):
            t = k / n if n else 0.0
            p = (int(math.floor(a[0] + (b[0] - a[0]) * t + 0.5)),
                 int(math.floor(a[1] + (b[1] - a[1]) * t + 0.5)))
            if p != last:
                self._dot(p[0], p[1], width, rgb)
                last = p
        return last

    def with_turtles(self, turtles):
        """A copy of the image with a triangle per turtle (x, yq, theta in metres), nose along the heading."""
        img = self.image.copy()
        ys, xs = np.mgrid[0:PIXELS, 0:PIXELS]
        for x, yq, theta in turtles:
            cx, cy = x * METER, yq * METER
            c, s = math.cos(theta), -math.sin(theta)        # image y points down
            pts = [(cx + 12 * c, cy + 12 * s),
                   (cx - 8 * c - 7 * s, cy - 8 * s + 7 * c),
                   (cx - 8 * c + 7 * s, cy - 8 * s - 7 * c)]
            lo_x, hi_x = int(max(0, min(p[0] for p in pts) - 1)), int(min(PIXELS, max(p[0] for p in pts) + 2))
            lo_y, hi_y = int(max(0, min(p[1] for p in pts) - 1)), int(min(PIXELS, max(p[1] for p in pts) + 2))
            if lo_x >= hi_x or lo_y >= hi_y:
                continue
            gx, gy = xs[lo_y:hi_y, lo_x:hi_x] + 0.5, ys[lo_y:hi_y, lo_x:hi_x] + 0.5
            pos = np.ones(gx.shape, dtype=bool)
            neg = np.ones(gx.shape, dtype=bool)
            edge = np.zeros(gx.shape, dtype=bool)
            for (ax, ay), (bx, by) in zip(pts, pts[1:] + pts[:1]):
                ex, ey = bx - ax, by - ay
                d = (ex * (gy - ay) - ey * (gx - ax)) / math.hypot(ex, ey)
                pos &= d >= 0.0
                neg &= d <= 0.0
                edge |= np.abs(d) < 1.0
            inside = pos | neg          # same side of all three edges, whichever the winding
            img[lo_y:hi_y, lo_x:hi_x][inside] = TURTLE_COLOR
            img[lo_y:hi_y, lo_x:hi_x][inside & edge] = TURTLE_OUTLINE
        return img
