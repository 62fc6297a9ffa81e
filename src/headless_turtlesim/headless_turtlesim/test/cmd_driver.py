#!/usr/bin/env python3
"""Test helper node: publishes a cmd_vel to turtle0..turtle{~count-1} at ~rate Hz of wall time.

With ~subscribe true it also subscribes to every pose, as a controller would.
"""
import math
import time

import rospy
from geometry_msgs.msg import Twist
from turtlesim.msg import Pose

if __name__ == '__main__':
    rospy.init_node('driver')
    n, rate = rospy.get_param('~count', 4), rospy.get_param('~rate', 50.0)
    pubs = [rospy.Publisher('turtle%d/cmd_vel' % k, Twist, queue_size=1) for k in range(n)]
    subs = [rospy.Subscriber('turtle%d/pose' % k, Pose, lambda m: None)
            for k in range(n)] if rospy.get_param('~subscribe', False) else []
    tw, k = Twist(), 0
    while not rospy.is_shutdown():
        k += 1
        tw.linear.x, tw.angular.z = 1.0, math.sin(0.05 * k)
        for p in pubs:
            p.publish(tw)
        time.sleep(1.0 / rate)       # wall time: sim time may race ahead or stand still
