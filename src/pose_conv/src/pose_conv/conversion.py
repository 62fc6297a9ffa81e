"""ROS-free conversion of a planar turtle pose into a 3-D position and quaternion."""
import math


def yaw_to_quaternion(yaw):
    """Return the unit quaternion (x, y, z, w) of a rotation by ``yaw`` radians about +z.

    The sign is chosen so that w >= 0 (the same rotation has two quaternions; a fixed choice
    keeps consecutive messages comparable).
    """
    half = 0.5 * math.remainder(yaw, 2.0 * math.pi)
    qz, qw = math.sin(half), math.cos(half)
    if qw < 0.0:
        qz, qw = -qz, -qw
    return (0.0, 0.0, qz, qw)


def is_finite_pose(x, y, theta):
    """True when every component of a turtle pose is a finite number."""
    return all(math.isfinite(v) for v in (x, y, theta))


def turtle_pose_to_pose3d(x, y, theta):
    """Convert a turtle pose (x, y, theta) to ((x, y, z), (qx, qy, qz, qw)) with z = 0.

    Raises ValueError for a non-finite pose: the caller decides how to report it.
    """
    if not is_finite_pose(x, y, theta):
        raise ValueError('non-finite pose x=%r y=%r theta=%r' % (x, y, theta))
    return (float(x), float(y), 0.0), yaw_to_quaternion(theta)


def child_frame_from_namespace(namespace, suffix='base_link'):
    """Return ``<ns>/base_link`` for a node namespace such as '/turtle2/' ('base_link' at root)."""
    ns = namespace.strip('/')
    return '%s/%s' % (ns, suffix) if ns else suffix
