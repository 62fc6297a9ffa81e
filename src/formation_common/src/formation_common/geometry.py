"""Plane geometry shared by the workspace's nodes: the one quaternion -> yaw, and a robot pose in the plane."""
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


def planar_pose(msg, frame_id):
    """(x, y, yaw) of a geometry_msgs/PoseStamped in frame ``frame_id`` (a leading '/' either side
    ignored), or None for another frame or a non-finite position or orientation: what every node
    that reads robot poses accepts (a caller warns, throttled, and keeps what it had)."""
    p, o = msg.pose.position, msg.pose.orientation
    yaw = quaternion_yaw(o.x, o.y, o.z, o.w)
    if msg.header.frame_id.lstrip('/') != frame_id.lstrip('/') or yaw is None \
            or not (math.isfinite(p.x) and math.isfinite(p.y)):
        return None
    return p.x, p.y, yaw
