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
from formation_safety.barriers import WALL_NORMALS, Barriers
from formation_safety.deadlock import Escape, bias_limit, right_push
from formation_safety.defaults import DEFAULTS, escape_time, validate
from formation_safety.unicycle import look_ahead_point, point_velocity, unicycle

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
        this robot's own pose. Returns a RobotResult.

        Past the choice of the neighbours in range (numpy, over the whole team), it is floats
        throughout: a handful of rows, where numpy's cost per call on arrays of one or two was
        most of the time (bench/robot_filter.md)."""
        v, w = np.asarray(wanted, float).reshape(2).tolist()
        if pose_age > self.pose_timeout:
            return RobotResult(np.zeros(2), max(abs(v), abs(w)) > 1e-6, True, False, False, 0, math.inf)
        x, y, th = np.asarray(pose, float).reshape(3).tolist()
        others = np.asarray(neighbours, float).reshape(-1, 4)
        closest, near = math.inf, []
        if len(others):
            centre_d = np.hypot(others[:, 0] - x, others[:, 1] - y)
            closest = float(centre_d.min())
            # each of the two may have moved towards the other since its pose was taken: the pair's
            # barrier distance grows by what both could have driven (a neighbour's 50 ms old pose,
            # 2.5 cm; a stale one's, more), and it counts from further away too
            extra = self.max_linear * (others[:, 3] + max(0.0, float(pose_age)))
            keep = centre_d <= self.range + extra
            if keep.any():
                near = np.column_stack((others[keep], extra[keep])).tolist()
        l = self.look_ahead
        c, s = math.cos(th), math.sin(th)
        px, py = look_ahead_point(x, y, c, s, l)
        wx, wy = point_velocity(c, s, v, w, l)                   # the point's wanted velocity
        points = [look_ahead_point(ox, oy, math.cos(oth), math.sin(oth), l) for ox, oy, oth, _, _ in near]
        escaping = False
        ux, uy = wx, wy
        if near and now is not None and self.escape_after > 0:
            away = self.escape.away(SELF, px, py, points, now)
            if away is not None:
                (ux, uy), escaping = away, True
        # every neighbour's barrier, this robot's share of its row; the right-hand bias
        rows = []
        nx, ny = ux, uy
        limit = bias_limit(self.point_distance, self.bias_range)
        turning = (1.0 if escaping else v) <= 0.0
        for (qx, qy), (_, _, _, age, more) in zip(points, near):
            dx, dy = px - qx, py - qy
            ds = self.point_distance + more
            h = dx * dx + dy * dy - ds * ds
            if self.bias != 0.0 and h < limit:
                ax, ay = right_push(ux, uy, -dx, -dy, self.point_distance, self.bias, self.bias_range, turning, c, s)
                nx, ny = nx + ax, ny + ay
            b = self.pair_rhs(dx, dy, h, 1.0 if age > self.pose_timeout else COOPERATING)
            if b is not None:
                rows.append((-2.0 * dx, -2.0 * dy, b))
        if self.world is not None:
            for (wnx, wny), hk in zip(WALL_NORMALS, self.wall_h(px, py)):
                if self.wall_row_active(hk):
                    rows.append((-wnx, -wny, self.gamma * hk))
        rows.extend(self.cap_rows(c, s))
        stopped, solved = False, False
        if escaping or not all(gx * nx + gy * ny <= b + 1e-9 for gx, gy, b in rows):
            solved = True
            self.qps += 1
            best = qp.nearest_rows(nx, ny, rows)   # exact: its two variables
            if best is None:
                nx, ny, stopped = 0.0, 0.0, True
            else:
                nx, ny = best
        cmd = np.array([0.0, 0.0] if stopped else unicycle(c, s, nx, ny, l))
        if now is not None:
            held = self.escape.note_speeds(SELF, math.hypot(wx, wy), math.hypot(nx, ny), escaping, now)
            self.held_since = (self.held_since if self.held_since is not None and self.held_since <= now
                               else now) if held else None
        acted = max(abs(cmd[0] - v), abs(cmd[1] - w)) > 1e-6
        return RobotResult(cmd, bool(acted), stopped, solved, escaping, len(near), closest)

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
