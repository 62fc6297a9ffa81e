"""The lossy_relay node: forwards geometry_msgs/PoseStamped from ``in`` to ``out`` through a
lossy, laggy link (formation_testbed.lossy_link), to show the formation still forms when poses
are lost and late (the paper proves convergence under such partial asynchrony).

Private parameters:
    ~drop       probability that a message is lost, [0, 1) (0.2)
    ~max_delay  largest lag, seconds of ROS time (0.3)
    ~seed       random seed (0), mixed with the node's namespace so that agents differ
"""
import collections
import sys
import threading
import zlib

import rospy
from geometry_msgs.msg import PoseStamped

from formation_testbed.lossy_link import LossyLink


def main():
    """Relays until shutdown."""
    rospy.init_node('lossy_relay')
    try:
        link = LossyLink(float(rospy.get_param('~drop', 0.2)), float(rospy.get_param('~max_delay', 0.3)),
                         int(rospy.get_param('~seed', 0)) * 7919 + zlib.crc32(rospy.get_namespace().encode()))
    except (TypeError, ValueError) as e:
        rospy.logfatal('lossy_relay: bad parameter: %s' % e)
        sys.exit(1)
    # The link delivers in order (release times never decrease), so the queue's head is always
    # the next message due: one thread sleeps (ROS time, woken by the clock) until it is.
    queue, cond = collections.deque(), threading.Condition()
    pub = rospy.Publisher('out', PoseStamped, queue_size=10)

    def on_msg(msg):
        with cond:
            release = link.admit(rospy.get_time())
            if release is not None:
                queue.append((release, msg))
                cond.notify()
    rospy.Subscriber('in', PoseStamped, on_msg, queue_size=10)
    rospy.loginfo('lossy_relay: %s -> %s, drop %.0f %%, lag up to %.3f s' % (
        rospy.resolve_name('in'), rospy.resolve_name('out'), 100 * link.drop, link.max_delay))
    while not rospy.is_shutdown():
        with cond:
            while not queue and not rospy.is_shutdown():
                cond.wait(1.0)          # woken by the next message; the 1 s only re-checks shutdown
            if not queue:
                break
            release, msg = queue[0]
        try:
            rospy.sleep(release - rospy.get_time())
        except rospy.ROSTimeMovedBackwardsException:
            pass                        # a simulator restart: deliver what is queued now
        except rospy.ROSInterruptException:
            break
        with cond:
            queue.popleft()
        pub.publish(msg)
    rospy.loginfo('lossy_relay: dropped %d of %d' % (link.dropped, link.sent))
