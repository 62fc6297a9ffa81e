"""The central safety filter, ROS-free: one quadratic program over every robot's look-ahead
point velocity per step (Wang, Ames, Egerstedt 2017), the barrier conditions of every pair and
wall and the caps as its constraints, and the deadlock rules.

The QP finds the velocities u closest to the wanted ones u^ (sum of ||u_i - u^_i||^2) that keep
every barrier condition (formation_safety.barriers). A pair already too close (late poses, a
robot a person drove there) is asked to separate only as fast as the caps allow in any
direction; when the QP is still infeasible, the robots of the violated constraints stop and the
rest are solved again with them held still. The right-hand bias and the escape
(formation_safety.deadlock) run before it.
"""
import numpy as np
from formation_common.params import settings

from formation_safety import qp
from formation_safety.barriers import Barriers, closest_approach
from formation_safety.deadlock import Escape, right_bias
from formation_safety.defaults import DEFAULTS, escape_time, validate
from formation_safety.unicycle import look_ahead_points, to_point_velocity, to_unicycle


class Result:
    """What one filter step did: ``cmd`` (n, 2) filtered (v, w); ``acted`` (n,) bool, the command
    differs from the wanted one; ``stopped`` indices stopped because their QP was infeasible;
    ``solved`` whether a QP was needed at all (False: every wanted velocity was already safe);
    ``escaping`` indices backing away from a neighbour after being held (see deadlock)."""

    def __init__(self, cmd, acted, stopped, solved, escaping=()):
        self.cmd, self.acted, self.stopped, self.solved = cmd, acted, stopped, solved
        self.escaping = list(escaping)


class SafetyFilter(Barriers):
    """Maps every robot's wanted (v, w) to the nearest safe (v, w); see the module docstring.

    ``world`` is (xmin, ymin, xmax, ymax) of the walls (the arena: a config's ``workspace``),
    or None for no walls.
    """

    def __init__(self, world, solver='cvxopt', **params):
        values = settings(params, DEFAULTS, validate)
        Barriers.__init__(self, world=world, **{k: values[k] for k in (
            'safety_distance', 'look_ahead', 'gamma', 'buffer', 'wall_margin', 'max_linear', 'max_angular')})
        self.bias, self.bias_range = values['bias'], values['bias_range']
        self.escape_after, self.escape_time = values['escape_after'], escape_time(params, values)
        self.solve_qp = qp.SOLVERS[solver]
        self.qps = 0   # QPs solved so far (for the benchmark's cost figures)
        self.escape = Escape(self.point_distance, self.bias_range, self.max_linear,
                             self.escape_after, self.escape_time)

    closest_approach = staticmethod(closest_approach)

    def biased(self, points, u_hat, pairs, h, theta=None, v=None):
        """Wanted point velocities with the deadlock-breaking right turn (deadlock.right_bias)."""
        return right_bias(points, u_hat, pairs, h, self.point_distance, self.bias, self.bias_range, theta, v)

    def filter(self, poses, wanted, active=None, now=None, ids=None, ages=None):
        """Filter wanted (v, w) (n, 2) of robots at poses (n, 3); returns a Result.

        ``active`` (n,) bool: robots whose command is ours to change; the others (no fresh
        wanted command: a paused controller, a person driving) are taken to stand still and
        every constraint with them is the active robot's alone. ``now`` (s, any clock) turns
        on the deadlock escape, which keeps state per robot between calls under ``ids`` (n
        hashable keys, default 0..n-1: give names when the robots passed can change).
        ``ages`` (n,) s of each pose (default 0): every pair's barrier distance grows by what
        the two could have driven since their poses were taken (Barriers.pair_barriers), as in
        the per-robot filter, so that late poses on a loaded machine are not taken as current.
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
        escaping = self.escape.escapes(points, u_hat, active, now, ids)
        pairs, hp = self.pair_barriers(points, ages)
        widx, wn, hw = self.wall_barriers(points)
        u_nom = self.biased(points, u_hat, pairs, hp, theta, np.where(escaping, 1.0, wanted[:, 0]))
        u_nom[~active] = 0.0
        fixed_u = np.zeros((n, 2))
        free = list(np.flatnonzero(active))
        stopped = []
        solved = False
        u = np.zeros((n, 2))
        if not escaping.any() and self.safe(points, u_hat, pairs, hp, widx, wn, hw) and np.array_equal(u_nom, u_hat):
            u = u_hat
        else:
            solved = True
            while free:
                g, b = self.constraints(points, theta, free, fixed_u, pairs, hp, widx, wn, hw)
                x = u_nom[free].ravel()
                if not (g @ x <= b + 1e-9).all():
                    # (a nominal that meets every row is the optimum itself; cvxopt's interior point
                    # can stop 'unknown' at its iteration limit on one, at a worse point)
                    self.qps += 1
                    x = qp.nearest(x, g, b, self.solve_qp)
                if x is not None:
                    u[free] = x.reshape(-1, 2)
                    break
                bad = self.violated(free, pairs, hp, widx, hw)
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
            self.escape.note_held(u_want, u, active, escaping, now, ids)
        return Result(cmd, acted, sorted(int(k) for k in stopped), solved, np.flatnonzero(escaping))
