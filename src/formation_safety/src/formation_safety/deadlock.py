"""The safety filters' deadlock rules, ROS-free: the right-hand bias near neighbours, the
escape of a robot held still, and the Blocked monitor.

Two robots head-on on a line would both stop at Ds. Before the QP every robot that is close to
a neighbour (within ``bias_range`` of Ds) and moving toward it has a part of that approach speed
turned to its right (``bias``), so both swerve to their own right and pass; a group swapping
places forms a roundabout. A robot turning in place while it faces a neighbour is biased the
same way (see ``right_bias``). The rule is deterministic and only acts near neighbours. It
leaves equilibria of its own: a turn-first robot close to a neighbour, its goal heading inside
the barrier, turns until the bias cancels its turn, and the pair holds still for ever (found
live under load, and in the model from starts with a pair 0.6-0.9 m apart). So, given the
time, a robot held still for ``escape_after`` s while it wants to move backs away from its
nearest neighbour for ``escape_time`` s (the QP keeps that safe too), and its controller has it
again from further away (``Escape``); once held, a robot stays held while the filter lets it
move at under HOLD_RELEASE of its wanted speed, so that the noisy poses of a real base, which
let a period through now and then, do not end the hold each time (four turtles knotted in
series 3 on Kobuki bases never backed away). ``Blocked`` reports a robot the filter has held
still for long although it wanted to move.
"""
import math

import numpy as np

from formation_safety.defaults import DEFAULTS
from formation_safety.unicycle import to_point_velocity

# m beyond the bias range at which an escape ends before its time: far enough for the robot
# to turn freely on the spot when its controller has it again
ESCAPE_CLEAR = 0.3

# "held still": the filter lets a robot's point move at less than HELD_FRACTION of the speed its
# controller wants, and that wanted speed is over HELD_MIN_SPEED m/s (Blocked and the escape)
HELD_MIN_SPEED = 0.02
HELD_FRACTION = 0.1
# the escape's hold, once begun, lasts while the filter lets the robot's point move at less than
# HOLD_RELEASE of the wanted speed (the knot's noisy let-throughs reached 25 %)
HOLD_RELEASE = 0.3


def held_still(wanted_speed, speed, min_speed=HELD_MIN_SPEED, fraction=HELD_FRACTION):
    """Robots held still, from their wanted and filtered point speeds: (n,) bool of arrays (n,),
    or a bool of two floats (one robot, the per-robot filter)."""
    return (wanted_speed > min_speed) & (speed < fraction * wanted_speed)


def bias_limit(point_distance, bias_range):
    """The pair barrier h below which the right-hand bias acts: the points within ``bias_range``
    of the barrier's distance."""
    return (point_distance + bias_range) ** 2 - point_distance ** 2


def right_push(ux, uy, dx, dy, point_distance, bias, bias_range, turning=False, cos_th=1.0, sin_th=0.0):
    """(ax, ay) the right-hand bias adds to one robot's wanted point velocity (ux, uy) for one
    neighbour whose point is (dx, dy) from its own (within the bias range: ``bias_limit``); (0, 0)
    when it does not approach it. ``turning``: the robot turns in place (wanted v <= 0), heading
    (cos_th, sin_th), and counts as approaching a neighbour it faces (see ``right_bias``)."""
    r = math.hypot(dx, dy)
    if r < 1e-9:
        return 0.0, 0.0
    sx, sy = dx / r, dy / r
    approach = ux * sx + uy * sy
    if turning:
        approach = max(approach, math.hypot(ux, uy) * (cos_th * sx + sin_th * sy))
    if approach <= 0.0:
        return 0.0, 0.0
    gain = bias * min(1.0, (point_distance + bias_range - r) / bias_range) * approach
    return gain * sy, -gain * sx


def right_bias(points, u_hat, pairs, h, point_distance, bias, bias_range, theta=None, v=None, robots=None):
    """Wanted point velocities with the deadlock-breaking right turn near neighbours.

    A robot turning in place (wanted v <= 0, given ``theta`` and ``v``) while it faces a
    neighbour counts as approaching it at its point's speed times the cosine of the angle
    between its heading and the neighbour: otherwise a turn-first controller whose goal is
    behind the neighbour turns back toward it as fast as the bias turns it away, and the two
    robots stay facing each other for ever (a livelock the Blocked monitor cannot see, since
    the robot keeps turning).

    ``robots``: the indices whose velocity is wanted (default every one); the per-robot filter
    asks for its own only (its neighbours' rows are theirs to bias).
    """
    if bias == 0.0 or not len(pairs):
        return u_hat
    h = np.asarray(h, float)
    near = np.flatnonzero(h < bias_limit(point_distance, bias_range))
    if not len(near):
        return u_hat
    turning = [False] * len(points) if v is None else (np.asarray(v, float) <= 0.0).tolist()
    pts, uh = np.asarray(points, float).tolist(), np.asarray(u_hat, float).tolist()
    th = None if theta is None else np.asarray(theta, float).tolist()
    u = np.array(u_hat, float)
    for i, j in np.asarray(pairs, int)[near].tolist():
        dx, dy = pts[j][0] - pts[i][0], pts[j][1] - pts[i][1]
        for k, sign in ((i, 1.0), (j, -1.0)):
            if robots is not None and k not in robots:
                continue
            turn = turning[k] and th is not None
            ax, ay = right_push(uh[k][0], uh[k][1], sign * dx, sign * dy, point_distance, bias, bias_range, turn,
                                math.cos(th[k]) if turn else 1.0, math.sin(th[k]) if turn else 0.0)
            u[k, 0] += ax
            u[k, 1] += ay
    return u


class Escape:
    """The deadlock escape's state per robot key: since when each has been held, and until when
    each escapes."""

    def __init__(self, point_distance, bias_range, max_linear, escape_after, escape_time):
        self.point_distance, self.bias_range, self.max_linear = point_distance, bias_range, max_linear
        self.escape_after, self.escape_time = escape_after, escape_time
        # robot key -> time it has been held since / its escape ends
        self.held_since, self.escape_until = {}, {}

    def escapes(self, points, u_hat, active, now, ids):
        """Robots escaping now get, in ``u_hat``, a point velocity straight away from their nearest
        neighbour's point at max_linear / 2 (``away``). (n,) bool of the robots escaping."""
        escaping = np.zeros(len(points), bool)
        if now is None or self.escape_after <= 0 or len(points) < 2:
            return escaping
        pts = None
        for k, key in enumerate(ids):
            if not active[k]:
                self.escape_until.pop(key, None)
                continue
            if key not in self.escape_until:
                continue
            if pts is None:
                pts = np.asarray(points, float).tolist()
            u = self.away(key, pts[k][0], pts[k][1], pts[:k] + pts[k + 1:], now)
            if u is not None:
                u_hat[k] = u
                escaping[k] = True
        return escaping

    def away(self, key, x, y, others, now):
        """The escape velocity (ux, uy) of the robot ``key`` whose point is (x, y), away from the
        nearest of ``others`` (a list of (x, y) points), or None when it does not escape: its
        escape ends at its time or once no neighbour is within the bias range plus ESCAPE_CLEAR."""
        until = self.escape_until.get(key, -math.inf)
        if until <= now or until - now > self.escape_time:   # (> : time went back)
            self.escape_until.pop(key, None)
            return None
        best, dx, dy = math.inf, 0.0, 0.0
        for ox, oy in others:
            r = math.hypot(x - ox, y - oy)
            if r < best:
                best, dx, dy = r, x - ox, y - oy
        if best >= self.point_distance + self.bias_range + ESCAPE_CLEAR or best < 1e-9:
            del self.escape_until[key]            # clear of every neighbour: done
            return None
        return 0.5 * self.max_linear * dx / best, 0.5 * self.max_linear * dy / best

    def note_held(self, u_want, u, active, escaping, now, ids):
        """Starts the escape of every robot held still for escape_after s while it wants to move
        (held: under HELD_FRACTION of its wanted speed; then until it moves at HOLD_RELEASE)."""
        wanted, speed = np.hypot(*u_want.T).tolist(), np.hypot(*u.T).tolist()
        for k, key in enumerate(ids):
            self.note_speeds(key, wanted[k], speed[k], escaping[k] or not active[k], now)

    def note_speeds(self, key, wanted_speed, speed, escaping, now):
        """One robot's step of ``note_held`` from its point's wanted and filtered speeds (floats);
        ``escaping`` True while it escapes (or is not the filter's to hold). Returns whether it is
        held now (under HELD_FRACTION of its wanted speed)."""
        held = not escaping and held_still(wanted_speed, speed)
        still = not escaping and held_still(wanted_speed, speed, fraction=HOLD_RELEASE)
        self.note(key, held, still, now)
        return held

    def note(self, key, held, still, now):
        """One robot's step for ``note_speeds``: ``held`` under HELD_FRACTION of its wanted speed,
        ``still`` under HOLD_RELEASE (both False while it escapes)."""
        if held or (still and key in self.held_since):
            since = self.held_since.setdefault(key, now)
            if since > now:                       # time went back
                since = self.held_since[key] = now
            if self.escape_after > 0 and now - since >= self.escape_after:
                self.escape_until[key] = now + self.escape_time
                del self.held_since[key]
        else:
            self.held_since.pop(key, None)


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
