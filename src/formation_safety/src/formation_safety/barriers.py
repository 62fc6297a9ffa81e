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


@functools.lru_cache(maxsize=None)
def star_pairs(k):
    """(k, 2) pairs (0, j) of robot 0 and each of k others (cached, read-only)."""
    pairs = np.column_stack((np.zeros(k, int), np.arange(1, k + 1)))
    pairs.flags.writeable = False
    return pairs


# the inward normals of the four walls, in the order of Barriers.wall_h: x >= xmin, x <= xmax,
# y >= ymin, y <= ymax
WALL_NORMALS = ((1.0, 0.0), (-1.0, 0.0), (0.0, 1.0), (0.0, -1.0))


@functools.lru_cache(maxsize=None)
def wall_rows(n):
    """(robot index (4n,), inward normal (4n, 2)) of the four walls of n points (cached,
    read-only), in the order of WALL_NORMALS."""
    idx = np.repeat(np.arange(n), 4)
    normals = np.tile(np.array(WALL_NORMALS), (n, 1))
    idx.flags.writeable = normals.flags.writeable = False
    return idx, normals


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
        # the fastest a pair's points can close on each other: both move
        self.pair_reach = 2.0 * self.max_point_speed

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
        d = points[0] - points[1:]
        ds = self.point_distance if extra is None else self.point_distance + np.asarray(extra, float)
        return star_pairs(k), (d * d).sum(axis=1) - ds ** 2

    def wall_h(self, x, y):
        """The four walls' barriers h (WALL_NORMALS' order) of a point (x, y): floats, or arrays of
        many points' coordinates."""
        xmin, ymin, xmax, ymax = self.world
        off = self.wall_margin + self.look_ahead
        return x - xmin - off, xmax - x - off, y - ymin - off, ymax - y - off

    def wall_barriers(self, points):
        """(robot index, inward normal (2,), h) for every wall of every point."""
        if self.world is None:
            return np.zeros(0, int), np.zeros((0, 2)), np.zeros(0)
        idx, normals = wall_rows(len(points))
        return idx, normals, np.column_stack(self.wall_h(points[:, 0], points[:, 1])).ravel()

    def wall_row_active(self, hk):
        """Whether a wall barrier h_k can bind: gamma h_k below the fastest a point can move
        towards the wall (otherwise its row holds for any velocity within the caps)."""
        return self.gamma * hk < self.max_point_speed

    def pair_rhs(self, dx, dy, hij, share=1.0):
        """The right-hand side b of a pair's row -2 d^T (u_i - u_j) <= b, d = (dx, dy) = p_i - p_j,
        for its barrier ``hij`` and the ``share`` of it these rows enforce; None when the caps
        cannot make the row active (it holds for any velocities)."""
        r = math.sqrt(dx * dx + dy * dy)
        b = share * self.gamma * hij
        # |2 d'(u_i - u_j)| <= 2 r (2 v_max): a pair that far apart cannot become active
        if 2.0 * r * self.pair_reach <= b:
            return None
        if hij < 0:
            # already too close (late poses, a robot driven by hand): ask for a separation
            # speed the caps can give, so that the pair can recover instead of freezing
            b = max(b, -share * r * self.separation_speed)
        return b

    def cap_rows(self, c, s):
        """The four rows (gx, gy, b) of a robot's caps |v| <= max_linear, |w| <= max_angular on its
        point velocity, heading (c, s) = (cos theta, sin theta): e.u and e_perp.u, both signs."""
        lin, ang = self.max_linear, self.max_angular * self.look_ahead
        return ((c, s, lin), (-c, -s, lin), (-s, c, ang), (s, -c, ang))

    def constraints(self, points, theta, free, fixed_u, pairs, hp, widx, wn, hw, shares=None):
        """Rows G, b of G u <= b over the free robots' stacked velocities; the other robots move
        with ``fixed_u``. ``shares`` (one per pair, default 1): the part of each pair's condition
        these rows enforce; the decentralised filter takes 1/2 of a pair whose other robot
        enforces the other half (Wang, Ames, Egerstedt 2017), 1 where it takes it all."""
        col = {int(k): c for c, k in enumerate(free)}
        m = 2 * len(col)
        pts = np.asarray(points, float).tolist()
        fixed = None
        gamma = self.gamma
        shares = [1.0] * len(hp) if shares is None else np.asarray(shares, float).tolist()
        entries, rhs = [], []            # (row, column, value) of the non-zero entries; b
        for (i, j), hij, share in zip(np.asarray(pairs, int).reshape(-1, 2).tolist(),
                                       np.asarray(hp, float).tolist(), shares):
            ci, cj = col.get(i), col.get(j)
            if ci is None and cj is None:
                continue
            dx, dy = pts[i][0] - pts[j][0], pts[i][1] - pts[j][1]
            b = self.pair_rhs(dx, dy, hij, share)
            if b is None:
                continue
            row = len(rhs)
            for k, c, sign in ((i, ci, -2.0), (j, cj, 2.0)):
                if c is not None:
                    entries += ((row, 2 * c, sign * dx), (row, 2 * c + 1, sign * dy))
                else:
                    if fixed is None:
                        fixed = np.asarray(fixed_u, float).tolist()
                    b -= sign * (dx * fixed[k][0] + dy * fixed[k][1])
            rhs.append(b)
        for k, nk, hk in zip(np.asarray(widx, int).tolist(), np.asarray(wn, float).reshape(-1, 2).tolist(),
                             np.asarray(hw, float).tolist()):
            c = col.get(k)
            if c is None or not self.wall_row_active(hk):
                continue
            row = len(rhs)
            entries += ((row, 2 * c, -nk[0]), (row, 2 * c + 1, -nk[1]))
            rhs.append(gamma * hk)
        for c, k in enumerate(col):
            for gx, gy, cap in self.cap_rows(math.cos(theta[k]), math.sin(theta[k])):
                row = len(rhs)
                entries += ((row, 2 * c, gx), (row, 2 * c + 1, gy))
                rhs.append(cap)
        g = np.zeros((len(rhs), m))
        if entries:
            r_, c_, v_ = zip(*entries)
            g[r_, c_] = v_
        return g, np.array(rhs, float)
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
