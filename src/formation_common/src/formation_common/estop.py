"""Listening to the emergency stop: every node that is a robot's last layer before its base (its
safety filter, the central filter, first_turn_then_move) commands zero while the latched
/emergency_stop (std_msgs/Bool, formation_safety's emergency_stop node) is true.

One subscription per process, shared by every node object in it (robot_nodes hosts every
agent's). Before any message has come nothing is stopped: a robot started without the lab's
emergency_stop node drives as before, and its base's command timeout is its stop."""
import threading

import rospy
from std_msgs.msg import Bool

TOPIC = '/emergency_stop'
_lock = threading.Lock()
_listener = None


class Listener:
    def __init__(self, topic=TOPIC):
        self.active = False
        self.sub = rospy.Subscriber(topic, Bool, self._on_msg, queue_size=1)

    def _on_msg(self, msg):
        if msg.data != self.active:
            (rospy.logwarn if msg.data else rospy.loginfo)(
                '%s: emergency stop %s' % (rospy.get_name(), 'on: commanding zero' if msg.data else 'released'))
        self.active = bool(msg.data)


def halted(listener):
    """True while ``listener``'s emergency stop is on, or once rospy's shutdown has begun: a
    robot's last layer then sends zero only. rospy runs the shutdown hooks (each node's last
    zero, rospy.on_shutdown) from its signal handler, in the middle of whatever the main thread
    was doing: a tick in flight there, or in a tick thread, would otherwise send its motion after
    that zero, and the base would drive on it until its timeout (first_turn_then_move's
    test_6_zero_twist_on_shutdown caught it in CI)."""
    return listener.active or rospy.core.is_shutdown_requested()


def listener():
    """The process's one Listener (made on the first call, after rospy.init_node)."""
    global _listener
    with _lock:
        if _listener is None:
            _listener = Listener()
        return _listener
