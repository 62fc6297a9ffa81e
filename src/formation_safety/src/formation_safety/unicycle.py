"""The look-ahead point of a unicycle, a single integrator: poses to points, (v, w) to point
velocities and back (Wang, Ames, Egerstedt 2017). ROS-free.

Robot i is represented by the point p_i a distance ``look_ahead`` (l) ahead of its centre,
p_i = x_i + l (cos th_i, sin th_i), whose velocity is
    u = v (cos th, sin th) + w l (-sin th, cos th)      and back   v = e . u,  w = (e_perp . u) / l.
"""
import numpy as np


def look_ahead_points(poses, l):
    """(n, 2) points a distance l ahead of poses (n, 3) = (x, y, theta)."""
    poses = np.asarray(poses, float).reshape(-1, 3)
    out = np.empty((len(poses), 2))
    out[:, 0] = poses[:, 0] + l * np.cos(poses[:, 2])
    out[:, 1] = poses[:, 1] + l * np.sin(poses[:, 2])
    return out


def to_point_velocity(theta, v, w, l):
    """Velocity (n, 2) of the look-ahead points of unicycles doing (v, w)."""
    theta, v, w = (np.asarray(a, float) for a in (theta, v, w))
    c, s = np.cos(theta), np.sin(theta)
    out = np.empty((max(c.size, v.size, w.size), 2))
    out[:, 0] = v * c - w * l * s
    out[:, 1] = v * s + w * l * c
    return out


def to_unicycle(theta, u, l):
    """(v, w) arrays of unicycles whose look-ahead points move with u (n, 2)."""
    theta = np.asarray(theta, float)
    u = np.asarray(u, float).reshape(-1, 2)
    c, s = np.cos(theta), np.sin(theta)
    return c * u[:, 0] + s * u[:, 1], (-s * u[:, 0] + c * u[:, 1]) / l


# One robot's twins of the three, in floats (the per-robot filter's step: numpy's cost per call on
# arrays of one row was most of its time). ``c, s`` are cos theta and sin theta.

def look_ahead_point(x, y, c, s, l):
    """(px, py) the point a distance l ahead of the centre (x, y), heading (c, s)."""
    return x + l * c, y + l * s


def point_velocity(c, s, v, w, l):
    """(ux, uy) the velocity of one unicycle's look-ahead point doing (v, w), heading (c, s)."""
    return v * c - w * l * s, v * s + w * l * c


def unicycle(c, s, ux, uy, l):
    """(v, w) of one unicycle, heading (c, s), whose look-ahead point moves with (ux, uy)."""
    return c * ux + s * uy, (-s * ux + c * uy) / l
