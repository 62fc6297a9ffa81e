"""The per-robot safety filter, ROS-free: one robot's own barrier certificate QP (Wang, Ames,
Egerstedt 2017, the decentralised form), over the neighbours within its sensing range.

Each robot of a pair takes its share of the pair's condition: robot i keeps
    -2 (p_i - p_j)^T u_i <= 1/2 gamma h_ij
and robot j the mirror row, so the two add up to the central pair row and every pair stays safe
while each robot solves a QP in its own two variables (formation_safety.barriers has the terms,
shared with the central filter). The walls and the caps are the robot's own. u_i = 0 meets every
row whenever the robot is in the safe set, so the QP is feasible there.

Poses have an age (a motion-capture frame's delivery, a loaded machine): every pair's barrier
distance is inflated by the distance the two could have moved since their poses were taken
(``max_linear`` times the sum of the two ages), so the certificate holds for where they may be
now, not only for where they were seen. A neighbour whose pose is older than ``pose_timeout``
may not be there any more, nor cooperate: it stays an obstacle at its last position, inflated
so, and the robot takes the whole of that pair's condition (share 1). A robot whose own pose is
stale stops. The deadlock rules of the
central filter act the same way per robot: the right-hand bias near a neighbour, the escape of a
robot held still (formation_safety.deadlock), and ``blocked_for`` reports how long it has been
held.
"""
import math

import numpy as np
from formation_common.params import positive_numbers, settings

from formation_safety import qp
from formation_safety.barriers import Barriers
from formation_safety.deadlock import Escape, held_still, right_bias
from formation_safety.defaults import DEFAULTS, escape_time, validate
from formation_safety.unicycle import look_ahead_points, to_point_velocity, to_unicycle

SELF = '.self'   # the robot's own key in the escape's state (no ROS name starts with a dot)
COOPERATING = 0.5   # the share of a pair's condition a robot takes when its neighbour takes the rest


def default_range(params=None, periods=3.0, period=0.05):
    """m within which neighbours count (``~range``): the distance two robots at their caps can
    close in ``periods`` control periods of ``period`` s, plus the barrier's own distance
    (safety distance, the two look-ahead offsets and the buffer), plus the distance beyond it
    where the right-hand bias starts."""
    p = dict(DEFAULTS, **(params or {}))
    closing = 2.0 * math.hypot(p['max_linear'], p['max_angular'] * p['look_ahead']) * periods * period
    return p['safety_distance'] + 2.0 * p['look_ahead'] + p['buffer'] + p['bias_range'] + closing


def validate_robot(options):
    """(name, reason) for every bad per-robot option (``range``, ``pose_timeout``)."""
    return positive_numbers(options)


class RobotResult:
    """One step of one robot: ``cmd`` (v, w); ``acted`` whether it differs from the wanted one;
    ``stopped`` its QP was infeasible or its own pose stale (zero command); ``solved`` a QP was
    needed; ``escaping`` it backs away from a neighbour; ``neighbours`` how many were in range;
    ``closest`` m to the nearest neighbour's centre (inf: none)."""

    def __init__(self, cmd, acted, stopped, solved, escaping, neighbours, closest):
        self.cmd, self.acted, self.stopped, self.solved = cmd, acted, stopped, solved
        self.escaping, self.neighbours, self.closest = escaping, neighbours, closest


class RobotFilter(Barriers):
    """Maps one robot's wanted (v, w) to the nearest (v, w) its own share of every barrier allows.

    ``world`` (xmin, ymin, xmax, ymax) of the walls or None; ``range`` m of the neighbours that
    count (default ``default_range``); ``pose_timeout`` s after which a pose is stale; the
    filter's tuning as the central one's (formation_safety.defaults).
    """

    def __init__(self, world, range=None, pose_timeout=1.0, **params):
        values = settings(params, DEFAULTS, validate)
        Barriers.__init__(self, world=world, **{k: values[k] for k in (
            'safety_distance', 'look_ahead', 'gamma', 'buffer', 'wall_margin', 'max_linear', 'max_angular')})
        self.bias, self.bias_range = values['bias'], values['bias_range']
        self.escape_after, self.escape_time = values['escape_after'], escape_time(params, values)
        self.range = default_range(values) if range is None else float(range)
        self.pose_timeout = float(pose_timeout)
        problems = validate_robot(dict(range=self.range, pose_timeout=self.pose_timeout))
        if problems:
            raise ValueError('; '.join('%s %s' % p for p in problems))
        self.escape = Escape(self.point_distance, self.bias_range, self.max_linear,
                             self.escape_after, self.escape_time)
        self.qps = 0
        self.held_since = None

    def filter(self, pose, wanted, neighbours=(), now=None, pose_age=0.0):
        """One step: ``pose`` (x, y, theta) of this robot, ``wanted`` (v, w), ``neighbours`` a
        list of (x, y, theta, age s) of the others (any number: those beyond ``range`` are left
        out), ``now`` s of any clock (turns on the escape and the held time), ``pose_age`` s of
        this robot's own pose. Returns a RobotResult."""
        wanted = np.asarray(wanted, float).reshape(2)
        if pose_age > self.pose_timeout:
            return RobotResult(np.zeros(2), bool(np.abs(wanted).max() > 1e-6), True, False, False, 0, math.inf)
        me = np.asarray(pose, float).reshape(3)
        others = np.asarray(neighbours, float).reshape(-1, 4)
        centre_d = np.hypot(others[:, 0] - me[0], others[:, 1] - me[1])
        closest = float(centre_d.min()) if len(others) else math.inf
        stale = others[:, 3] > self.pose_timeout
        # each of the two may have moved towards the other since its pose was taken: the pair's
        # barrier distance grows by what both could have driven (a neighbour's 50 ms old pose,
        # 2.5 cm; a stale one's, more), and it counts from further away too
        extra = self.max_linear * (others[:, 3] + max(0.0, float(pose_age)))
        near = centre_d <= self.range + extra
        others, stale, extra = others[near], stale[near], extra[near]
        if not len(others):
            alone = self._alone(me, wanted, now, closest)
            if alone is not None:
                return alone
        poses = np.empty((len(others) + 1, 3))
        poses[0], poses[1:] = me, others[:, :3]
        theta = poses[:, 2]
        points = look_ahead_points(poses, self.look_ahead)
        n = len(poses)
        u_want = np.zeros((n, 2))
        u_want[0] = to_point_velocity(theta[:1], wanted[:1], wanted[1:], self.look_ahead)[0]
        u_hat = u_want.copy()
        active = np.zeros(n, bool)
        active[0] = True
        ids = [SELF] + [('n', k) for k in range(n - 1)]
        escaping = self.escape.escapes(points, u_hat, active, now, ids)
        pairs, hp = self.neighbour_barriers(points, extra)
        widx, wn, hw = self.wall_barriers(points[:1])
        v_nom = np.zeros(n)
        v_nom[0] = wanted[0]
        v_nom[escaping] = 1.0
        u_nom = right_bias(points, u_hat, pairs, hp, self.point_distance, self.bias, self.bias_range, theta, v_nom,
                           robots=(0,))
        shares = np.where(stale, 1.0, COOPERATING)
        g, b = self.constraints(points, theta, [0], np.zeros((n, 2)), pairs, hp, widx, wn, hw, shares)
        u, stopped, solved = u_nom[0], False, False
        if not escaping[0] and (g @ u_nom[0] <= b + 1e-9).all():
            pass
        else:
            solved = True
            self.qps += 1
            x = qp.nearest_2d(u_nom[0], g, b)   # exact: its two variables
            if x is None:
                u, stopped = np.zeros(2), True
            else:
                u = x
        v, w = to_unicycle(theta[:1], u.reshape(1, 2), self.look_ahead)
        cmd = np.array([float(v[0]), float(w[0])])
        if stopped:
            cmd[:] = 0.0
        if now is not None:
            self.escape.note_held(u_want[:1], u.reshape(1, 2), active[:1], escaping[:1], now, ids[:1])
            held = bool(held_still([math.hypot(*u_want[0])], [math.hypot(*u)])[0]) and not escaping[0]
            self.held_since = (self.held_since if self.held_since is not None and self.held_since <= now
                               else now) if held else None
        acted = bool(np.abs(cmd - wanted).max() > 1e-6)
        return RobotResult(cmd, acted, stopped, solved, bool(escaping[0]), n - 1, closest)

    def _alone(self, me, wanted, now, closest):
        """The result of ``filter`` for a robot with no neighbour in range, when no wall's row
        can be active and the wanted command is within the caps: the wanted command itself,
        computed with the same arithmetic as the full path (the same floats), without building
        the QP. None when a wall or a cap may act (the full path decides). Most calls of a
        spread-out team are these (87 % in series 1): 77 us a call on average there, against
        237 us with the full path (numpy's overhead on arrays of one; doc/pacing.md, 2026-12-19;
        the full path has been made cheaper since: bench/robot_filter.md)."""
        c, s = np.cos(me[2]), np.sin(me[2])
        l = self.look_ahead
        if self.world is not None:
            xmin, ymin, xmax, ymax = self.world
            off = self.wall_margin + l
            px, py = me[0] + l * c, me[1] + l * s
            # wall_barriers' h of each wall, in scalars (numpy's overhead on arrays of one is most
            # of what this saves); the nearest wall decides, by constraints()' own rule
            if self.wall_row_active(min(px - xmin - off, xmax - px - off, py - ymin - off, ymax - py - off)):
                return None
        v, w = wanted[0], wanted[1]
        ux, uy = v * c - w * l * s, v * s + w * l * c          # to_point_velocity
        along, across = c * ux + s * uy, -s * ux + c * uy       # the cap rows: e.u and e_perp.u
        if abs(along) > self.max_linear + 1e-9 or abs(across) > self.max_angular * l + 1e-9:
            return None
        if now is not None:                  # not held (it moves as it wants): Escape.note_held
            self.escape.held_since.pop(SELF, None)
            self.held_since = None
        cmd = np.array([float(along), float(across / l)])      # to_unicycle
        return RobotResult(cmd, bool(np.abs(cmd - wanted).max() > 1e-6), False, False, False, 0, closest)

    def blocked_for(self, now):
        """s this robot has been held still although it wants to move (0: it is not)."""
        return 0.0 if self.held_since is None else now - self.held_since


class RobotTeam:
    """Every robot of a team on its own RobotFilter, seeing the others' poses as they are now:
    the central SafetyFilter's interface (``filter`` returns a central.Result) for the ROS-free
    model of the loop and the benchmarks, where each robot's filter runs on its own robot."""

    def __init__(self, world, n, **params):
        self.robots = [RobotFilter(world, **params) for _ in range(n)]
        self.look_ahead = self.robots[0].look_ahead
        self.safety_distance = self.robots[0].safety_distance

    @property
    def qps(self):
        return sum(r.qps for r in self.robots)

    def filter(self, poses, wanted, active=None, now=None, ids=None, ages=None):
        """Each robot filters its own wanted (v, w) seeing every other one's pose (``ages`` (n,)
        s of each pose, default 0); ``active`` (n,) bool, the robots whose command is theirs
        to filter (the others' wanted command passes through)."""
        from formation_safety.central import Result
        poses = np.asarray(poses, float).reshape(-1, 3)
        wanted = np.asarray(wanted, float).reshape(-1, 2)
        n = len(poses)
        ages = np.zeros(n) if ages is None else np.asarray(ages, float)
        active = np.ones(n, bool) if active is None else np.asarray(active, bool)
        cmd, stopped, escaping, solved = wanted.copy(), [], [], False
        for k in np.flatnonzero(active):
            others = np.column_stack((np.delete(poses, k, axis=0), np.delete(ages, k)))
            r = self.robots[k].filter(poses[k], wanted[k], others, now=now, pose_age=ages[k])
            cmd[k] = r.cmd
            solved |= r.solved
            if r.stopped:
                stopped.append(int(k))
            if r.escaping:
                escaping.append(int(k))
        acted = np.abs(cmd - wanted).max(axis=1) > 1e-6
        return Result(cmd, acted, stopped, solved, escaping)
