"""The report's three test series (section 4.4) as data and small geometric helpers, ROS-free."""
import math
from collections import namedtuple

import numpy as np

from headless_turtlesim.kinematics import WORLD



class Series(namedtuple('Series', 'description first final rotation')):
    """One test series of the report: the formation it starts in, the one it must end in, and
    the rotation (rad, counter-clockwise) it adds on the way. The steps are in scenario.py."""

    def final_theta(self, theta):
        """The rotation the series ends in, from the configured one."""
        return theta + self.rotation


SERIES = {
    1: Series('square, then line', 'square', 'line', 0.0),
    2: Series('square, then the top-left turtle is driven away and the rest keep the formation',
              'square', 'square', 0.0),
    3: Series('line, then rotated 90 degrees counter-clockwise', 'line', 'line', math.pi / 2),
}


def top_left_slot(z, r=None):
    """Index of the agent whose slot is the formation's top-left corner (smallest x - y, then
    largest y), in the world frame after the rotation ``r``."""
    t = np.asarray(z, float)
    if r is not None:
        t = t @ np.asarray(r, float).T
    return int(min(range(len(t)), key=lambda i: (round(t[i, 0] - t[i, 1], 9), -t[i, 1])))


def drive_away_target(position, centroid, distance, world=WORLD, margin=1.0):
    """Where a person would drive a turtle ``distance`` metres away from the formation: directly
    away from the centroid when that stays inside the world, else the direction (tried every 15
    degrees from there) that gets it farthest, capped at ``distance``."""
    p = np.asarray(position, float)
    away = p - np.asarray(centroid, float)
    base = math.atan2(away[1], away[0]) if np.hypot(*away) > 1e-9 else 0.0
    best = None
    for k in range(24):
        for sign in (1, -1):
            ang = base + sign * math.radians(15 * k)
            u = np.array([math.cos(ang), math.sin(ang)])
            reach = _reach(p, u, world, margin)
            d = min(distance, reach)
            if best is None or d > best[0] + 1e-9:
                best = (d, p + d * u)
            if d >= distance - 1e-9:
                return best[1]
    return best[1]


def _reach(p, u, world, margin):
    """How far from p along unit u before leaving [margin, world - margin]^2."""
    lim = []
    for k in range(2):
        if u[k] > 1e-12:
            lim.append((world - margin - p[k]) / u[k])
        elif u[k] < -1e-12:
            lim.append((margin - p[k]) / u[k])
    return max(0.0, min(lim)) if lim else 0.0
