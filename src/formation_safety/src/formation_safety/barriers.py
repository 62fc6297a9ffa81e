"""The barrier certificates of a team of unicycles' look-ahead points (Wang, Ames, Egerstedt
2017): every pair's and every wall's barrier h, and the linear conditions on the point
velocities that keep them forward invariant, with the robots' caps. ROS-free.

For every pair the barrier h_ij = ||p_i - p_j||^2 - Ds^2 >= 0 stays invariant when
    -2 (p_i - p_j)^T (u_i - u_j) <= gamma h_ij
and, for every wall, h = (distance of p to the wall) - (wall_margin + l) the same way
(-n^T u <= gamma h, n the wall's inward normal), together with the robot's caps |v| <= max_linear,
|w| <= max_angular (linear in u). Ds = safety_distance + 2 l + buffer keeps the centres at least
safety_distance apart (each centre is within l of its point).

In discrete time with the command held over dt, a pair's barrier obeys
h(t + dt) = h + 2 dp^T du dt + |du|^2 dt^2 >= (1 - gamma dt) h, so gamma dt <= 1 keeps it exactly
for single integrators; ``buffer`` absorbs the unicycle's turning during a step and pose lag.
u = 0 for every robot satisfies every condition whenever the robots are in the safe set.
"""
import functools
import math

import numpy as np


@functools.lru_cache(maxsize=None)
def pair_indices(n):
    """(i, j) index arrays of every pair i < j of n robots (cached: called every step)."""
    i, j = np.triu_indices(n, 1)
    i.flags.writeable = j.flags.writeable = False
    return i, j


def closest_approach(poses):
    """(distance, i, j) of the closest pair of centres; (inf, -1, -1) with fewer than two."""
    xy = np.asarray(poses, float).reshape(-1, 3)[:, :2]
    if len(xy) < 2:
        return math.inf, -1, -1
    i, j = pair_indices(len(xy))
    d = np.hypot(*(xy[i] - xy[j]).T)
    k = int(np.argmin(d))
    return float(d[k]), int(i[k]), int(j[k])


class Barriers:
    """The barrier terms and conditions for given tuning; ``world`` is (xmin, ymin, xmax, ymax)
    of the walls, or None for no walls."""

    def __init__(self, safety_distance, look_ahead, gamma, buffer, wall_margin, max_linear,
                 max_angular, world):
        self.safety_distance, self.look_ahead, self.gamma = safety_distance, look_ahead, gamma
        self.buffer, self.wall_margin = buffer, wall_margin
        self.max_linear, self.max_angular = max_linear, max_angular
        self.world = None if world is None else tuple(float(v) for v in world)
        self.point_distance = self.safety_distance + 2.0 * self.look_ahead + self.buffer
        # fastest a look-ahead point can move within the caps (for pruning constraints)
        self.max_point_speed = math.hypot(self.max_linear, self.max_angular * self.look_ahead)
        # a violated pair separates at this look-ahead point speed: any direction can do it
        self.separation_speed = 0.5 * min(self.max_linear, self.max_angular * self.look_ahead)

    def pair_barriers(self, points, ages=None):
        """h_ij for i < j: (pairs (k, 2) int, h (k,)). ``ages`` (n,) s of each robot's pose:
        each of a pair may have driven max_linear times its age towards the other since, so the
        pair's point distance grows by their sum (as neighbour_barriers' ``extra``)."""
        i, j = pair_indices(len(points))
        d = points[i] - points[j]
        ds = self.point_distance
        if ages is not None:
            ages = np.maximum(np.asarray(ages, float), 0.0)
            ds = ds + self.max_linear * (ages[i] + ages[j])
        return np.column_stack((i, j)), (d * d).sum(axis=1) - ds ** 2

    def neighbour_barriers(self, points, extra=None):
        """h_0j of robot 0 and each other point j: (pairs (k, 2) int, h (k,)); ``extra`` (k,)
        m added to the point distance of each neighbour (a stale one's possible travel)."""
        k = len(points) - 1
        pairs = np.column_stack((np.zeros(k, int), np.arange(1, k + 1)))
        d = points[0] - points[1:]
        ds = self.point_distance + (np.zeros(k) if extra is None else np.asarray(extra, float))
        return pairs, (d * d).sum(axis=1) - ds ** 2

    def wall_barriers(self, points):
        """(robot index, inward normal (2,), h) for every wall of every point."""
        if self.world is None:
            return np.zeros(0, int), np.zeros((0, 2)), np.zeros(0)
        xmin, ymin, xmax, ymax = self.world
        off = self.wall_margin + self.look_ahead
        n = len(points)
        idx = np.repeat(np.arange(n), 4)
        normals = np.tile(np.array([[1.0, 0.0], [-1.0, 0.0], [0.0, 1.0], [0.0, -1.0]]), (n, 1))
        x, y = points[:, 0], points[:, 1]
        h = np.column_stack((x - xmin - off, xmax - x - off, y - ymin - off, ymax - y - off)).ravel()
        return idx, normals, h

    def wall_row_active(self, hk):
        """Whether a wall barrier h_k can bind: gamma h_k below the fastest a point can move
        towards the wall (otherwise its row holds for any velocity within the caps)."""
        return self.gamma * hk < self.max_point_speed

    def constraints(self, points, theta, free, fixed_u, pairs, hp, widx, wn, hw, shares=None):
        """Rows G, b of G u <= b over the free robots' stacked velocities; the other robots move
        with ``fixed_u``. ``shares`` (one per pair, default 1): the part of each pair's condition
        these rows enforce; the decentralised filter takes 1/2 of a pair whose other robot
        enforces the other half (Wang, Ames, Egerstedt 2017), 1 where it takes it all."""
        col = -np.ones(len(points), int)
        col[free] = np.arange(len(free))
        m = 2 * len(free)
        rows, rhs = [], []
        reach = 2.0 * self.max_point_speed
        shares = np.ones(len(hp)) if shares is None else np.asarray(shares, float)
        for (i, j), hij, share in zip(pairs, hp, shares):
            if col[i] < 0 and col[j] < 0:
                continue
            d = points[i] - points[j]
            r = math.sqrt(float(d @ d))
            # |2 d'(u_i - u_j)| <= 2 r (2 v_max): a pair that far apart cannot become active
            if 2.0 * r * reach <= share * self.gamma * hij:
                continue
            row = np.zeros(m)
            b = share * self.gamma * hij
            if hij < 0:
                # already too close (late poses, a robot driven by hand): ask for a separation
                # speed the caps can give, so that the pair can recover instead of freezing
                b = max(b, -share * r * self.separation_speed)
            for k, sign in ((i, -2.0), (j, 2.0)):
                if col[k] >= 0:
                    row[2 * col[k]:2 * col[k] + 2] = sign * d
                else:
                    b -= sign * float(d @ fixed_u[k])
            rows.append(row)
            rhs.append(b)
        for k, nk, hk in zip(widx, wn, hw):
            if col[k] < 0 or not self.wall_row_active(hk):
                continue
            row = np.zeros(m)
            row[2 * col[k]:2 * col[k] + 2] = -nk
            rows.append(row)
            rhs.append(self.gamma * hk)
        for c, k in enumerate(free):
            e = np.array([math.cos(theta[k]), math.sin(theta[k])])
            ep = np.array([-e[1], e[0]])
            for vec, cap in ((e, self.max_linear), (ep, self.max_angular * self.look_ahead)):
                for sign in (1.0, -1.0):
                    row = np.zeros(m)
                    row[2 * c:2 * c + 2] = sign * vec
                    rows.append(row)
                    rhs.append(cap)
        return np.array(rows).reshape(-1, m), np.array(rhs)

    def safe(self, points, u, pairs, hp, widx, wn, hw):
        """True when velocities u already keep every barrier condition (caps not checked)."""
        if len(pairs):
            d = points[pairs[:, 0]] - points[pairs[:, 1]]
            du = u[pairs[:, 0]] - u[pairs[:, 1]]
            if (-2.0 * (d * du).sum(axis=1) > self.gamma * hp).any():
                return False
        if len(widx) and (-(wn * u[widx]).sum(axis=1) > self.gamma * hw).any():
            return False
        return True

    @staticmethod
    def violated(free, pairs, hp, widx, hw):
        """The free robots of every barrier already below zero (sorted indices)."""
        bad = set()
        for (i, j), hij in zip(pairs, hp):
            if hij < 0:
                bad.update(k for k in (i, j) if k in free)
        for k, hk in zip(widx, hw):
            if hk < 0 and k in free:
                bad.add(k)
        return sorted(int(k) for k in bad)
