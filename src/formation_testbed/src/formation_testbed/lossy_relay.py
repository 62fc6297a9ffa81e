"""The lossy_relay node: forwards geometry_msgs/PoseStamped from ``in`` to ``out`` through a
lossy, laggy link (formation_testbed.lossy_link), to show the formation still forms when poses
are lost and late (the paper proves convergence under such partial asynchrony).

Private parameters:
    ~drop       probability that a message is lost, [0, 1) (0.2)
    ~max_delay  largest lag, seconds of ROS time (0.3)
    ~seed       random seed (0), mixed with the node's namespace so that agents differ
"""
import sys
import zlib

import rospy
from geometry_msgs.msg import PoseStamped

from formation_testbed.lossy_link import LossyLink, LossyRelay


def main():
    """Relays until shutdown."""
    rospy.init_node('lossy_relay')
    try:
        link = LossyLink(float(rospy.get_param('~drop', 0.2)), float(rospy.get_param('~max_delay', 0.3)),
                         int(rospy.get_param('~seed', 0)) * 7919 + zlib.crc32(rospy.get_namespace().encode()))
    except (TypeError, ValueError) as e:
        rospy.logfatal('lossy_relay: bad parameter: %s' % e)
        sys.exit(1)
    relay = LossyRelay(link)
    pub = rospy.Publisher('out', PoseStamped, queue_size=10)
    rospy.Subscriber('in', PoseStamped, lambda msg: relay.offer(msg, rospy.get_time()), queue_size=10)
    rospy.loginfo('lossy_relay: %s -> %s, drop %.0f %%, lag up to %.3f s' % (
        rospy.resolve_name('in'), rospy.resolve_name('out'), 100 * link.drop, link.max_delay))

    def sleep(dt):
        """ROS time; False at shutdown."""
        try:
            rospy.sleep(dt)
        except rospy.ROSTimeMovedBackwardsException:
            pass                        # a simulator restart: deliver what is queued now
        except rospy.ROSInterruptException:
            return False
        return True
    relay.run(pub.publish, rospy.get_time, sleep, lambda: not rospy.is_shutdown())
    rospy.loginfo('lossy_relay: dropped %d of %d' % (link.dropped, link.sent))
