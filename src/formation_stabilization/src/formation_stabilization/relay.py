"""The lossy_relay node: forwards geometry_msgs/PoseStamped from ``in`` to ``out`` through a
lossy, laggy link (formation_stabilization.lossy), to show the formation still forms when poses
are lost and late (the paper proves convergence under such partial asynchrony).

Private parameters:
    ~drop       probability that a message is lost, [0, 1) (0.2)
    ~max_delay  largest lag, seconds of ROS time (0.3)
    ~seed       random seed (0), mixed with the node's namespace so that agents differ
"""
import heapq
import itertools
import sys
import threading
import time
import zlib

import rospy
from geometry_msgs.msg import PoseStamped

from formation_stabilization.lossy import LossyLink


def main():
    """Relays until shutdown."""
    rospy.init_node('lossy_relay')
    try:
        link = LossyLink(float(rospy.get_param('~drop', 0.2)), float(rospy.get_param('~max_delay', 0.3)),
                         int(rospy.get_param('~seed', 0)) * 7919 + zlib.crc32(rospy.get_namespace().encode()))
    except (TypeError, ValueError) as e:
        rospy.logfatal('lossy_relay: bad parameter: %s' % e)
        sys.exit(1)
    queue, lock, order = [], threading.Lock(), itertools.count()
    pub = rospy.Publisher('out', PoseStamped, queue_size=10)

    def on_msg(msg):
        with lock:
            release = link.admit(rospy.get_time())
            if release is not None:
                heapq.heappush(queue, (release, next(order), msg))
    rospy.Subscriber('in', PoseStamped, on_msg, queue_size=10)
    rospy.loginfo('lossy_relay: %s -> %s, drop %.0f %%, lag up to %.3f s' % (
        rospy.resolve_name('in'), rospy.resolve_name('out'), 100 * link.drop, link.max_delay))
    while not rospy.is_shutdown():
        now = rospy.get_time()
        due = []
        with lock:
            while queue and queue[0][0] <= now:
                due.append(heapq.heappop(queue)[2])
        for msg in due:
            pub.publish(msg)
        time.sleep(0.001)   # wall time: ROS time may run many times faster
    rospy.loginfo('lossy_relay: dropped %d of %d' % (link.dropped, link.sent))
