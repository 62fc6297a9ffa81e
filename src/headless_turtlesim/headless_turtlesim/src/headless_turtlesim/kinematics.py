"""Turtlesim's world and turtle kinematics, vectorised over turtles, with no ROS dependency.

Positions are kept the way turtlesim keeps them: x to the right and y in Qt coordinates
(pointing down, y_qt = H - y_world), in metres, as doubles. Poses are converted on the way out.
"""
import math

import numpy as np

PI = 3.14159265                                   # turtlesim's own constant (turtle.h), not math.pi
PIXELS = 500                                      # canvas width and height in pixels
METER = 45                                        # pixels per metre (height of a turtle image)
WORLD = float(np.float32((PIXELS - 1) / METER))   # 11.088889122009277, float32 as in turtlesim
CENTER = WORLD / 2.0
DT = 0.016                                        # fixed step, the QTimer interval in seconds
TIMEOUT = 1.0                                     # a command stops acting after this long
LIMIT = 1e6                                       # larger inputs are refused: they only overflow

WALL_WARNING = 'Oh no! I hit the wall! (Clamping from [x=%f, y=%f])'


def normalize_angle(theta):
    """Wrap an angle into [-PI, PI) exactly as turtlesim does (scalar or array)."""
    return theta - 2 * PI * np.floor((theta + PI) / (2 * PI))


def unicycle_step(x, y, theta, v, w, dt=DT):
    """One turtle's step in world coordinates, driven by (v, w): the same arithmetic as
    Swarm.step (turn first, then move along the new heading), without walls or the command
    timeout. The ROS-free models (formation_testbed.simulate) step turtles with it."""
    theta = float(normalize_angle(theta + w * dt))
    return x + math.cos(theta) * v * dt, y + math.sin(theta) * v * dt, theta


def valid(*values):
    """True if every value is a finite number no larger in magnitude than LIMIT."""
    for v in values:
        try:
            f = float(v)
        except (TypeError, ValueError):
            return False
        if not math.isfinite(f) or abs(f) > LIMIT:
            return False
    return True


class Swarm:
    """State of every turtle as parallel arrays; index i is the i-th turtle still alive.

    ``world`` m, the side of the square world (turtlesim's WORLD; the ROS-free model of the loop
    takes a larger one for teams that do not fit turtlesim's)."""

    def __init__(self, world=WORLD):
        self.world = float(world)
        self.x = np.zeros(0)
        self.yq = np.zeros(0)
        self.theta = np.zeros(0)
        self.vx = np.zeros(0)
        self.vy = np.zeros(0)
        self.w = np.zeros(0)
        self.last_cmd = np.zeros(0)

    def __len__(self):
        return len(self.x)

    _fields = ('x', 'yq', 'theta', 'vx', 'vy', 'w', 'last_cmd')

    def add(self, x, y, theta, now):
        """Append a turtle at world (x, y, theta), not clamped until its first step; returns its index."""
        row = (x, self.world - y, theta, 0.0, 0.0, 0.0, now)
        for name, v in zip(self._fields, row):
            setattr(self, name, np.append(getattr(self, name), float(v)))
        return len(self.x) - 1

    def remove(self, i):
        """Delete turtle i; later turtles move down one index."""
        for name in self._fields:
            setattr(self, name, np.delete(getattr(self, name), i))

    def command(self, i, vx, vy, w, now):
        """Take a cmd_vel (linear.x, linear.y, angular.z) received at time now."""
        self.vx[i], self.vy[i], self.w[i], self.last_cmd[i] = vx, vy, w, now

    def teleport_absolute(self, i, x, y, theta):
        """Move turtle i to world (x, y, theta); y above the world is pulled down silently, as turtlesim."""
        self.x[i] = x
        self.yq[i] = max(0.0, self.world - y)
        self.theta[i] = theta

    def teleport_relative(self, i, linear, angular):
        """Turn by angular, then move linear metres along the new heading."""
        self.theta[i] += angular
        self.x[i] += math.cos(self.theta[i]) * linear
        self.yq[i] -= math.sin(self.theta[i]) * linear

    def step(self, now, dt=DT, timeout=TIMEOUT):
        """Advance every turtle by dt; return the indices that hit a wall and where they were (Qt coords)."""
        stale = (now - self.last_cmd) > timeout
        if stale.any():
            self.vx[stale] = 0.0
            self.vy[stale] = 0.0
            self.w[stale] = 0.0
        theta = normalize_angle(self.theta + self.w * dt)
        self.theta = theta
        c, s = np.cos(theta), np.sin(theta)
        self.x += (c * self.vx - s * self.vy) * dt
        self.yq -= (s * self.vx + c * self.vy) * dt
        world = self.world
        out = (self.x < 0) | (self.x > world) | (self.yq < 0) | (self.yq > world)
        hits = []
        if out.any():
            idx = np.nonzero(out)[0]
            hits = [(int(i), float(self.x[i]), float(self.yq[i])) for i in idx]
            np.clip(self.x, 0.0, world, out=self.x)
            np.clip(self.yq, 0.0, world, out=self.yq)
        return hits

    def pose(self, i):
        """World pose (x, y, theta, linear_velocity, angular_velocity) of turtle i, as turtlesim publishes it."""
        vx, vy = self.vx[i], self.vy[i]
        return (float(self.x[i]), float(self.world - self.yq[i]), float(self.theta[i]),
                math.sqrt(vx * vx + vy * vy), float(self.w[i]))

    def poses(self):
        """All poses as a list of (x, y, theta, linear_velocity, angular_velocity) tuples."""
        lin = np.sqrt(self.vx * self.vx + self.vy * self.vy)
        return list(zip(self.x.tolist(), (self.world - self.yq).tolist(), self.theta.tolist(),
                        lin.tolist(), self.w.tolist()))
