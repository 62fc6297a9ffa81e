"""formation_common.geometry.planar_pose: the robot poses every pose-reading node accepts."""
import math
from types import SimpleNamespace as NS

from formation_common.geometry import planar_pose


def stamped(x, y, qz, qw, frame='world'):
    return NS(header=NS(frame_id=frame), pose=NS(position=NS(x=x, y=y, z=0.0),
                                                 orientation=NS(x=0.0, y=0.0, z=qz, w=qw)))


def test_a_pose_in_the_frame_gives_x_y_and_yaw():
    x, y, yaw = planar_pose(stamped(1.0, 2.0, math.sin(0.25), math.cos(0.25)), 'world')
    assert (x, y) == (1.0, 2.0) and math.isclose(yaw, 0.5)
    assert planar_pose(stamped(1.0, 2.0, 0.0, 1.0, '/world'), 'world') == (1.0, 2.0, 0.0)


def test_another_frame_or_a_non_finite_pose_is_refused():
    assert planar_pose(stamped(1.0, 2.0, 0.0, 1.0, 'map'), 'world') is None
    assert planar_pose(stamped(float('nan'), 2.0, 0.0, 1.0), 'world') is None
    assert planar_pose(stamped(1.0, float('inf'), 0.0, 1.0), 'world') is None
    assert planar_pose(stamped(1.0, 2.0, 0.0, 0.0), 'world') is None          # a zero quaternion
