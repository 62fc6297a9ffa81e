"""Plane geometry shared by the workspace's nodes: the one quaternion -> yaw."""
import math


def quaternion_yaw(qx, qy, qz, qw):
    """Yaw (rad) of a quaternion, ignoring roll and pitch; None if it is non-finite or zero.

    Written with w^2 + x^2 - y^2 - z^2 instead of 1 - 2(y^2 + z^2) so that a non-normalised
    quaternion still gives the right angle.
    """
    q = (qx, qy, qz, qw)
    if not all(math.isfinite(c) for c in q) or math.fsum(c * c for c in q) < 1e-12:
        return None
    return math.atan2(2.0 * (qw * qz + qx * qy), qw * qw + qx * qx - qy * qy - qz * qz)
