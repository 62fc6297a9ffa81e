"""Safety barrier certificates for a team of unicycles (Wang, Ames, Egerstedt 2017), ROS-free.

Each robot i is represented by the point p_i a distance ``look_ahead`` (l) ahead of its centre,
p_i = x_i + l (cos th_i, sin th_i), which is a single integrator: its velocity u_i is
    u = v (cos th, sin th) + w l (-sin th, cos th)      and back   v = e . u,  w = (e_perp . u) / l.
One quadratic program per step finds the velocities u closest to the wanted ones u^ (sum of
||u_i - u^_i||^2) that keep, for every pair, the barrier h_ij = ||p_i - p_j||^2 - Ds^2 >= 0
forward invariant:
    -2 (p_i - p_j)^T (u_i - u_j) <= gamma h_ij
and, for every wall, h = (distance of p to the wall) - (wall_margin + l) the same way
(-n^T u <= gamma h, n the wall's inward normal), together with the robot's caps |v| <= max_linear,
|w| <= max_angular (linear in u). Ds = safety_distance + 2 l + buffer keeps the centres at least
safety_distance apart (each centre is within l of its point).

In discrete time with the command held over dt, a pair's barrier obeys
h(t + dt) = h + 2 dp^T du dt + |du|^2 dt^2 >= (1 - gamma dt) h, so gamma dt <= 1 keeps it exactly
for single integrators; ``buffer`` absorbs the unicycle's turning during a step and pose lag.

u = 0 for every robot satisfies every constraint whenever the robots are in the safe set, so the
QP is feasible there. A pair already too close (late poses, a robot a person drove there) is
asked to separate only as fast as the caps allow in any direction; when the QP is still
infeasible, the robots of the violated constraints stop and the rest are solved again with them
held still.

Deadlock: two robots head-on on a line would both stop at Ds. Before the QP every robot that is
close to a neighbour (within ``bias_range`` of Ds) and moving toward it has a part of that
approach speed turned to its right (``bias``), so both swerve to their own right and pass;
a group swapping places forms a roundabout. A robot turning in place while it faces a
neighbour is biased the same way (see ``biased``). The rule is deterministic and only acts near
neighbours. It leaves equilibria of its own: a turn-first robot close to a neighbour, its goal
heading inside the barrier, turns until the bias cancels its turn, and the pair holds still
for ever (found live under load, and in the model from starts with a pair 0.6-0.9 m apart).
So, given the time (``filter(..., now=)``), a robot held still for ``escape_after`` s while it
wants to move backs away from its nearest neighbour for ``escape_time`` s (the QP keeps that
safe too), and its controller has it again from further away. ``Blocked`` reports a robot the
filter has held still for long although it wanted to move.
"""
import functools
import math

import numpy as np
from formation_common.params import positive_numbers, settings

from headless_turtlesim.kinematics import WORLD

# One place for the filter's tuning; the node reads the same names as private params.
DEFAULTS = dict(
    safety_distance=0.5,   # m, between centres
    look_ahead=0.1,        # m, l
    gamma=5.0,             # 1/s, class-K gain (gamma * 0.05 s command period = 0.25 <= 1)
    buffer=0.1,            # m, added to the point distance: turning within a step, pose and command lag
                           # (0.02 m let live 8-turtle runs on a loaded machine come 0.41 m close)
    wall_margin=0.25,      # m, centre to wall (half the default safety distance: a robot's radius)
    max_linear=0.5,        # m/s, first_turn_then_move's default cap
    max_angular=1.5,       # rad/s, idem
    bias=3.0,              # right turn per unit approach speed near a neighbour (0 = none)
    bias_range=0.3,        # m beyond Ds where the right bias starts
    escape_after=1.0,      # s a robot is held still while it wants to move before it backs away (0 = never)
    escape_time=1.0,       # s it then moves away from its nearest neighbour instead
)

# m beyond the bias range at which an escape ends before its time: far enough for the robot
# to turn freely on the spot when its controller has it again
ESCAPE_CLEAR = 0.3

# "held still": the filter lets a robot's point move at less than HELD_FRACTION of the speed its
# controller wants, and that wanted speed is over HELD_MIN_SPEED m/s (Blocked and the escape)
HELD_MIN_SPEED = 0.02
HELD_FRACTION = 0.1


def held_still(wanted_speed, speed, min_speed=HELD_MIN_SPEED, fraction=HELD_FRACTION):
    """(n,) bool: robots held still, from their wanted and filtered point speeds (n,)."""
    wanted_speed, speed = np.asarray(wanted_speed, float), np.asarray(speed, float)
    return (wanted_speed > min_speed) & (speed < fraction * wanted_speed)

# the parameters that may be 0 (every other one must be > 0)
MAY_BE_ZERO = ('buffer', 'wall_margin', 'bias', 'bias_range', 'escape_after')


def validate(params):
    """Return a list of (name, reason) for every bad filter parameter."""
    return positive_numbers({name: params.get(name, default) for name, default in DEFAULTS.items()},
                            or_zero=MAY_BE_ZERO)


@functools.lru_cache(maxsize=None)
def _pair_indices(n):
    """(i, j) index arrays of every pair i < j of n robots (cached: called every step)."""
    i, j = np.triu_indices(n, 1)
    i.flags.writeable = j.flags.writeable = False
    return i, j


def look_ahead_points(poses, l):
    """(n, 2) points a distance l ahead of poses (n, 3) = (x, y, theta)."""
    poses = np.asarray(poses, float).reshape(-1, 3)
    return poses[:, :2] + l * np.column_stack((np.cos(poses[:, 2]), np.sin(poses[:, 2])))


def to_point_velocity(theta, v, w, l):
    """Velocity (n, 2) of the look-ahead points of unicycles doing (v, w)."""
    theta, v, w = (np.asarray(a, float) for a in (theta, v, w))
    c, s = np.cos(theta), np.sin(theta)
    return np.column_stack((v * c - w * l * s, v * s + w * l * c))


def to_unicycle(theta, u, l):
    """(v, w) arrays of unicycles whose look-ahead points move with u (n, 2)."""
    theta = np.asarray(theta, float)
    u = np.asarray(u, float).reshape(-1, 2)
    c, s = np.cos(theta), np.sin(theta)
    return c * u[:, 0] + s * u[:, 1], (-s * u[:, 0] + c * u[:, 1]) / l


class Result:
    """What one filter step did: ``cmd`` (n, 2) filtered (v, w); ``acted`` (n,) bool, the command
    differs from the wanted one; ``stopped`` indices stopped because their QP was infeasible;
    ``solved`` whether a QP was needed at all (False: every wanted velocity was already safe);
    ``escaping`` indices backing away from a neighbour after being held (see the module doc)."""

    def __init__(self, cmd, acted, stopped, solved, escaping=()):
        self.cmd, self.acted, self.stopped, self.solved = cmd, acted, stopped, solved
        self.escaping = list(escaping)


def _solve_qp_cvxopt(p, q, g, h):
    """min 1/2 x'Px + q'x s.t. Gx <= h; None when infeasible or not solved."""
    from cvxopt import matrix, solvers
    solvers.options['show_progress'] = False
    try:
        sol = solvers.qp(matrix(p), matrix(q), matrix(g), matrix(h))
    except (ValueError, ArithmeticError):
        return None
    x = None if sol['x'] is None else np.array(sol['x']).ravel()
    if sol['status'] != 'optimal':
        # 'unknown': cvxopt stopped at its iteration limit (seen on two robots by a wall, with
        # u = 0 feasible). Its last iterate is taken when it is feasible.
        if x is None or not np.all(np.isfinite(x)) or (np.asarray(g) @ x - np.asarray(h)).max() > 1e-7:
            return None
    return x


def _solve_qp_scipy(p, q, g, h):
    """The same QP with scipy's SLSQP (kept for the cost comparison in bench/safety.py)."""
    from scipy.optimize import minimize
    x0 = np.zeros(len(q))
    res = minimize(lambda x: 0.5 * x @ p @ x + q @ x, x0, jac=lambda x: p @ x + q, method='SLSQP',
                   constraints=[dict(type='ineq', fun=lambda x: h - g @ x, jac=lambda x: -g)],
                   options=dict(maxiter=200, ftol=1e-10))
    if not res.success or (g @ res.x - h).max() > 1e-6:
        return None
    return res.x


SOLVERS = dict(cvxopt=_solve_qp_cvxopt, scipy=_solve_qp_scipy)


class SafetyFilter:
    """Maps every robot's wanted (v, w) to the nearest safe (v, w); see the module docstring.

    ``world`` is (xmin, ymin, xmax, ymax) of the walls, or None for no walls.
    """

    def __init__(self, world=(0.0, 0.0, WORLD, WORLD), solver='cvxopt', **params):
        for name, value in settings(params, DEFAULTS, validate).items():
            setattr(self, name, value)
        self.world = None if world is None else tuple(float(v) for v in world)
        self.point_distance = self.safety_distance + 2.0 * self.look_ahead + self.buffer
        # fastest a look-ahead point can move within the caps (for pruning constraints)
        self.max_point_speed = math.hypot(self.max_linear, self.max_angular * self.look_ahead)
        # a violated pair separates at this look-ahead point speed: any direction can do it
        self.separation_speed = 0.5 * min(self.max_linear, self.max_angular * self.look_ahead)
        self.solve_qp = SOLVERS[solver]
        self.qps = 0   # QPs solved so far (for the benchmark's cost figures)
        # deadlock escape (filter(..., now=)): robot key -> time it has been held since / its
        # escape ends
        self.held_since, self.escape_until = {}, {}

    # --- the pieces ----------------------------------------------------------------------------
    def pair_barriers(self, points):
        """h_ij for i < j: (pairs (k, 2) int, h (k,))."""
        i, j = _pair_indices(len(points))
        d = points[i] - points[j]
        return np.column_stack((i, j)), (d * d).sum(axis=1) - self.point_distance ** 2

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

    def biased(self, points, u_hat, pairs, h, theta=None, v=None):
        """Wanted point velocities with the deadlock-breaking right turn near neighbours.

        A robot turning in place (wanted v <= 0, given ``theta`` and ``v``) while it faces a
        neighbour counts as approaching it at its point's speed times the cosine of the angle
        between its heading and the neighbour: otherwise a turn-first controller whose goal is
        behind the neighbour turns back toward it as fast as the bias turns it away, and the two
        robots stay facing each other for ever (a livelock the Blocked monitor cannot see, since
        the robot keeps turning).
        """
        if self.bias == 0.0 or not len(pairs):
            return u_hat
        turning = np.zeros(len(points), bool) if v is None else np.asarray(v, float) <= 0.0
        heading = None if theta is None else np.column_stack((np.cos(theta), np.sin(theta)))
        speed = np.hypot(u_hat[:, 0], u_hat[:, 1])
        u = u_hat.copy()
        near = h < (self.point_distance + self.bias_range) ** 2 - self.point_distance ** 2
        for (i, j), hij in zip(pairs[near], h[near]):
            d = points[j] - points[i]
            r = math.hypot(*d)
            if r < 1e-9:
                continue
            n = d / r
            closeness = min(1.0, (self.point_distance + self.bias_range - r) / self.bias_range)
            for k, nk in ((i, n), (j, -n)):
                approach = float(u_hat[k] @ nk)
                if turning[k] and heading is not None:
                    approach = max(approach, speed[k] * float(heading[k] @ nk))
                if approach > 0.0:
                    u[k] += self.bias * closeness * approach * np.array([nk[1], -nk[0]])
        return u

    def _constraints(self, points, theta, free, fixed_u, pairs, hp, widx, wn, hw):
        """Rows G, b of G u <= b over the free robots' stacked velocities."""
        col = -np.ones(len(points), int)
        col[free] = np.arange(len(free))
        m = 2 * len(free)
        rows, rhs = [], []
        reach = 2.0 * self.max_point_speed
        for (i, j), hij in zip(pairs, hp):
            if col[i] < 0 and col[j] < 0:
                continue
            d = points[i] - points[j]
            r = math.sqrt(float(d @ d))
            # |2 d'(u_i - u_j)| <= 2 r (2 v_max): a pair that far apart cannot become active
            if 2.0 * r * reach <= self.gamma * hij:
                continue
            row = np.zeros(m)
            b = self.gamma * hij
            if hij < 0:
                # already too close (late poses, a robot driven by hand): ask for a separation
                # speed the caps can give, so that the pair can recover instead of freezing
                b = max(b, -r * self.separation_speed)
            for k, sign in ((i, -2.0), (j, 2.0)):
                if col[k] >= 0:
                    row[2 * col[k]:2 * col[k] + 2] = sign * d
                else:
                    b -= sign * float(d @ fixed_u[k])
            rows.append(row)
            rhs.append(b)
        for k, nk, hk in zip(widx, wn, hw):
            if col[k] < 0 or self.max_point_speed <= self.gamma * hk:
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

    # --- one step ------------------------------------------------------------------------------
    def filter(self, poses, wanted, active=None, now=None, ids=None):
        """Filter wanted (v, w) (n, 2) of robots at poses (n, 3); returns a Result.

        ``active`` (n,) bool: robots whose command is ours to change; the others (no fresh
        wanted command: a paused controller, a person driving) are taken to stand still and
        every constraint with them is the active robot's alone. ``now`` (s, any clock) turns
        on the deadlock escape, which keeps state per robot between calls under ``ids`` (n
        hashable keys, default 0..n-1: give names when the robots passed can change).
        """
        poses = np.asarray(poses, float).reshape(-1, 3)
        wanted = np.asarray(wanted, float).reshape(-1, 2)
        n = len(poses)
        active = np.ones(n, bool) if active is None else np.asarray(active, bool)
        ids = list(range(n)) if ids is None else list(ids)
        theta = poses[:, 2]
        points = look_ahead_points(poses, self.look_ahead)
        u_want = to_point_velocity(theta, wanted[:, 0], wanted[:, 1], self.look_ahead)
        u_want[~active] = 0.0
        u_hat = u_want.copy()
        escaping = self._escapes(points, u_hat, active, now, ids)
        pairs, hp = self.pair_barriers(points)
        widx, wn, hw = self.wall_barriers(points)
        u_nom = self.biased(points, u_hat, pairs, hp, theta, np.where(escaping, 1.0, wanted[:, 0]))
        u_nom[~active] = 0.0
        fixed_u = np.zeros((n, 2))
        free = list(np.flatnonzero(active))
        stopped = []
        solved = False
        u = np.zeros((n, 2))
        if not escaping.any() and self._safe(points, u_hat, pairs, hp, widx, wn, hw) and np.array_equal(u_nom, u_hat):
            u = u_hat
        else:
            solved = True
            while free:
                g, b = self._constraints(points, theta, free, fixed_u, pairs, hp, widx, wn, hw)
                m = 2 * len(free)
                self.qps += 1
                x = self.solve_qp(2.0 * np.eye(m), -2.0 * u_nom[free].ravel(), g, b)
                if x is None and self.solve_qp is not _solve_qp_scipy:
                    x = _solve_qp_scipy(2.0 * np.eye(m), -2.0 * u_nom[free].ravel(), g, b)  # a second opinion
                if x is not None:
                    u[free] = x.reshape(-1, 2)
                    break
                bad = self._violated(free, pairs, hp, widx, hw)
                if not bad:
                    bad = list(free)
                stopped.extend(bad)
                free = [k for k in free if k not in bad]
        v, w = to_unicycle(theta, u, self.look_ahead)
        cmd = np.column_stack((v, w))
        cmd[~active] = wanted[~active]
        cmd[stopped] = 0.0
        acted = np.abs(cmd - wanted).max(axis=1) > 1e-6
        if now is not None:
            self._note_held(u_want, u, active, escaping, now, ids)
        return Result(cmd, acted, sorted(int(k) for k in stopped), solved, np.flatnonzero(escaping))

    # --- the deadlock escape -------------------------------------------------------------------
    def _escapes(self, points, u_hat, active, now, ids):
        """Robots escaping now get, in ``u_hat``, a point velocity straight away from their nearest
        neighbour's point at max_linear / 2; an escape ends at its time or once no neighbour is
        within the bias range plus ESCAPE_CLEAR. (n,) bool of the robots escaping."""
        escaping = np.zeros(len(points), bool)
        if now is None or self.escape_after <= 0 or len(points) < 2:
            return escaping
        for k, key in enumerate(ids):
            until = self.escape_until.get(key, -math.inf)
            if not active[k] or until <= now or until - now > self.escape_time:   # (> : time went back)
                self.escape_until.pop(key, None)
                continue
            d = points[k] - points
            r = np.hypot(d[:, 0], d[:, 1])
            r[k] = math.inf
            j = int(np.argmin(r))
            if r[j] >= self.point_distance + self.bias_range + ESCAPE_CLEAR or r[j] < 1e-9:
                del self.escape_until[key]            # clear of every neighbour: done
                continue
            u_hat[k] = 0.5 * self.max_linear * d[j] / r[j]
            escaping[k] = True
        return escaping

    def _note_held(self, u_want, u, active, escaping, now, ids):
        """Starts the escape of every robot held still for escape_after s while it wants to move."""
        held = held_still(np.hypot(*u_want.T), np.hypot(*u.T)) & active & ~escaping
        for k, key in enumerate(ids):
            if held[k]:
                since = self.held_since.setdefault(key, now)
                if since > now:                       # time went back
                    since = self.held_since[key] = now
                if self.escape_after > 0 and now - since >= self.escape_after:
                    self.escape_until[key] = now + self.escape_time
                    del self.held_since[key]
            else:
                self.held_since.pop(key, None)

    def _safe(self, points, u, pairs, hp, widx, wn, hw):
        """True when velocities u already keep every barrier condition and cap."""
        if len(pairs):
            d = points[pairs[:, 0]] - points[pairs[:, 1]]
            du = u[pairs[:, 0]] - u[pairs[:, 1]]
            if (-2.0 * (d * du).sum(axis=1) > self.gamma * hp).any():
                return False
        if len(widx) and (-(wn * u[widx]).sum(axis=1) > self.gamma * hw).any():
            return False
        return True

    @staticmethod
    def _violated(free, pairs, hp, widx, hw):
        bad = set()
        for (i, j), hij in zip(pairs, hp):
            if hij < 0:
                bad.update(k for k in (i, j) if k in free)
        for k, hk in zip(widx, hw):
            if hk < 0 and k in free:
                bad.add(k)
        return sorted(int(k) for k in bad)

    # --- measures --------------------------------------------------------------------------
    @staticmethod
    def closest_approach(poses):
        """(distance, i, j) of the closest pair of centres; (inf, -1, -1) with fewer than two."""
        xy = np.asarray(poses, float).reshape(-1, 3)[:, :2]
        if len(xy) < 2:
            return math.inf, -1, -1
        i, j = _pair_indices(len(xy))
        d = np.hypot(*(xy[i] - xy[j]).T)
        k = int(np.argmin(d))
        return float(d[k]), int(i[k]), int(j[k])


class Blocked:
    """Tracks robots the filter keeps (nearly) still although they want to move.

    A robot is held when it wants its look-ahead point to move faster than ``min_speed`` and the
    filter lets it move less than ``fraction`` of that; ``update`` returns the robots held for at
    least ``after`` seconds (each reported once per hold) and ``held_for`` how long each has been.
    """

    def __init__(self, n, look_ahead=DEFAULTS['look_ahead'], after=5.0, min_speed=HELD_MIN_SPEED,
                 fraction=HELD_FRACTION):
        self.l, self.after, self.min_speed, self.fraction = look_ahead, after, min_speed, fraction
        self.since = [None] * n
        self.reported = [False] * n

    def update(self, t, poses, wanted, cmd):
        poses = np.asarray(poses, float).reshape(-1, 3)
        uw = to_point_velocity(poses[:, 2], *np.asarray(wanted, float).reshape(-1, 2).T, self.l)
        uc = to_point_velocity(poses[:, 2], *np.asarray(cmd, float).reshape(-1, 2).T, self.l)
        held = held_still(np.hypot(*uw.T), np.hypot(*uc.T), self.min_speed, self.fraction)
        new = []
        for k in range(len(poses)):
            if held[k]:
                if self.since[k] is None:
                    self.since[k] = t
                if not self.reported[k] and t - self.since[k] >= self.after:
                    self.reported[k] = True
                    new.append(k)
            else:
                self.since[k], self.reported[k] = None, False
        return new

    def held_for(self, t):
        return [0.0 if s is None else t - s for s in self.since]
