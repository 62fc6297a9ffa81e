"""ROS node wrapping pose_conv.conversion: turtlesim/Pose -> PoseStamped + tf.

``PoseConv`` is also hosted, once per agent, by formation_stabilization's one-process
``robot_nodes`` node: it then gets fully resolved names (``/turtle2/pose``, ...) and reads its
parameters from where this node reads its own (``/turtle2/pose_conv/...``).
"""

import rospy
import tf2_ros
from geometry_msgs.msg import PoseStamped, TransformStamped
from turtlesim.msg import Pose
from formation_common.tick import loop_publisher
from formation_common.throttle import every

from pose_conv.conversion import turtle_pose_to_pose3d
from pose_conv.params import check_params

LOG_PERIOD = 5.0  # wall s between repeats of a throttled message (per object, not per code line)


class PoseConv(object):
    """Republishes each turtlesim Pose as a stamped robot pose and a tf transform.

    ``pose_topic``/``robot_pose_topic``: the names subscribed and published (relative by
    default: resolved in the node's namespace, remappable). ``broadcaster``: a shared
    tf2_ros.TransformBroadcaster (one is made when None and ``publish_tf``). ``label`` starts
    every log line (the one-process node names the agent there). ``local``: callables that get
    each published robot pose message directly, in this process (the one-process node hands
    them to the agent's own controller, as a nodelet manager passes messages between nodelets:
    no serialisation and no loopback connection); the topic is published all the same.
    ``pose_topic`` None: no subscription; the host calls ``convert`` with each pose (the
    one-process node fed from /team_poses).
    """

    def __init__(self, frame_id, child_frame_id, publish_tf, pose_topic='pose',
                 robot_pose_topic='robot_pose', broadcaster=None, label='pose_conv', local=()):
        self.frame_id = frame_id
        self.child_frame_id = child_frame_id
        self.publish_tf = publish_tf
        self.label = label
        self.local = list(local)
        self.pub = loop_publisher(robot_pose_topic, PoseStamped, wall_queue=10)
        if publish_tf:
            self.broadcaster = broadcaster or tf2_ros.TransformBroadcaster()
        else:
            self.broadcaster = None
        self._last_tf_stamp = None
        self.sub = None if pose_topic is None else rospy.Subscriber(pose_topic, Pose, self.on_pose, queue_size=10)

    def on_pose(self, msg):
        self.convert(msg.x, msg.y, msg.theta)

    def convert(self, px, py, theta, stamp=None):
        """One planar pose (m, m, rad) out as robot_pose (stamped ``stamp``, default now), to the
        local receivers and tf. Returns the robot_pose message (None: the pose was dropped)."""
        try:
            (x, y, z), (qx, qy, qz, qw) = turtle_pose_to_pose3d(px, py, theta)
        except ValueError as err:
            # throttled per object: one process hosting many agents (robot_nodes) shows each one's
            every(LOG_PERIOD, (self.label, 'pose', id(self)), rospy.logwarn, '%s: dropping pose: %s' % (self.label, err))
            return None
        stamp = rospy.Time.now() if stamp is None else stamp
        out = PoseStamped()
        out.header.stamp = stamp
        out.header.frame_id = self.frame_id
        out.pose.position.x, out.pose.position.y, out.pose.position.z = x, y, z
        o = out.pose.orientation
        o.x, o.y, o.z, o.w = qx, qy, qz, qw
        self.pub.publish(out)
        for deliver in self.local:
            deliver(out)      # the message is not changed after this: receivers may keep it
        # Under sim time two poses can share one clock tick; tf2 listeners warn about
        # TF_REPEATED_DATA for a repeated stamp, so only the first of them goes to tf.
        if self.broadcaster is not None and stamp != self._last_tf_stamp:
            self._last_tf_stamp = stamp
            t = TransformStamped()
            t.header = out.header
            t.child_frame_id = self.child_frame_id
            t.transform.translation.x, t.transform.translation.y = x, y
            t.transform.translation.z = z
            t.transform.rotation = out.pose.orientation
            self.broadcaster.sendTransform(t)
        return out


def main():
    """Run the pose_conv node (one per turtle, in the turtle's namespace).

    Subscribes ``pose`` (turtlesim/Pose); publishes ``robot_pose`` (geometry_msgs/PoseStamped)
    and, optionally, the tf transform ``~frame_id`` -> ``~child_frame_id``.

    Private parameters:
      ~frame_id (str, default 'world'): frame of robot_pose and parent frame of the transform.
      ~child_frame_id (str, default '<namespace without slashes>/base_link', e.g.
          'turtle2/base_link'): child frame of the transform.
      ~publish_tf (bool, default true): broadcast the transform on /tf.
    """
    rospy.init_node('pose_conv')
    values, problems = check_params(lambda name, default: rospy.get_param('~' + name, default),
                                   rospy.get_namespace())
    for p in problems:
        rospy.logfatal('pose_conv: ' + p)
    if problems:
        raise SystemExit(1)
    frame_id, child, publish_tf = values
    PoseConv(frame_id, child, publish_tf)
    rospy.loginfo('pose_conv: %spose -> %srobot_pose (frame %s)%s'
                  % (rospy.get_namespace(), rospy.get_namespace(), frame_id,
                     ', tf %s -> %s' % (frame_id, child) if publish_tf else ''))
    rospy.spin()
