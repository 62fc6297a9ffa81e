"""node_common.status_message: the one ~status builder of the formation node and the coordinator
(no node needed: rospy.Time and the message class only)."""
import math

import rospy

from formation_stabilization import node_common

SQUARE = [[0, 0], [0, 3], [3, 3], [3, 0]]
AGENTS = ['turtle0', 'turtle1', 'turtle2', 'turtle3']


def build(started=None, reached_at=None, error=0.2):
    return node_common.status_message(rospy.Time(5), 'world', 'square', 0.5, SQUARE, AGENTS, error,
                                      started, reached_at, 3, ['turtle3'], ['turtle1'])


def test_before_every_pose_is_in():
    st = build()
    assert st.header.stamp == rospy.Time(5) and st.header.frame_id == 'world'
    assert (st.formation, st.theta, st.change) == ('square', 0.5, 3)
    assert list(st.positions) == [0.0, 0.0, 0.0, 3.0, 3.0, 3.0, 3.0, 0.0]
    assert list(st.agents) == AGENTS
    assert math.isnan(st.shape_error)            # no shape error before the first update
    assert st.started.is_zero() and st.reached_at.is_zero()
    assert not st.reached and math.isnan(st.reached_in)
    assert list(st.waiting) == ['turtle3'] and list(st.silent) == ['turtle1']


def test_started_not_reached():
    st = build(started=rospy.Time(2))
    assert st.shape_error == 0.2 and st.started == rospy.Time(2)
    assert not st.reached and st.reached_at.is_zero() and math.isnan(st.reached_in)


def test_reached():
    st = build(started=rospy.Time(2), reached_at=rospy.Time(4, 500000000))
    assert st.reached and st.reached_at == rospy.Time(4, 500000000)
    assert abs(st.reached_in - 2.5) < 1e-12
