"""ROS node wrapping pose_conv.conversion: turtlesim/Pose -> PoseStamped + tf."""
import rospy
import tf2_ros
from geometry_msgs.msg import PoseStamped, TransformStamped
from turtlesim.msg import Pose

from pose_conv.conversion import child_frame_from_namespace, turtle_pose_to_pose3d


class PoseConv(object):
    """Republishes each turtlesim Pose as a stamped robot pose and a tf transform."""

    def __init__(self, frame_id, child_frame_id, publish_tf):
        self.frame_id = frame_id
        self.child_frame_id = child_frame_id
        self.publish_tf = publish_tf
        self.pub = rospy.Publisher('robot_pose', PoseStamped, queue_size=10)
        self.broadcaster = tf2_ros.TransformBroadcaster() if publish_tf else None
        self._last_tf_stamp = None
        self.sub = rospy.Subscriber('pose', Pose, self.on_pose, queue_size=10)

    def on_pose(self, msg):
        try:
            (x, y, z), (qx, qy, qz, qw) = turtle_pose_to_pose3d(msg.x, msg.y, msg.theta)
        except ValueError as err:
            rospy.logwarn_throttle(5.0, 'pose_conv: dropping pose: %s' % err)
            return
        stamp = rospy.Time.now()
        out = PoseStamped()
        out.header.stamp = stamp
        out.header.frame_id = self.frame_id
        out.pose.position.x, out.pose.position.y, out.pose.position.z = x, y, z
        o = out.pose.orientation
        o.x, o.y, o.z, o.w = qx, qy, qz, qw
        self.pub.publish(out)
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
    frame_id = rospy.get_param('~frame_id', 'world')
    child = rospy.get_param('~child_frame_id', child_frame_from_namespace(rospy.get_namespace()))
    publish_tf = rospy.get_param('~publish_tf', True)
    for name, value in (('~frame_id', frame_id), ('~child_frame_id', child)):
        if not isinstance(value, str) or not value.strip('/'):
            rospy.logfatal('pose_conv: parameter %s must be a non-empty frame name, got %r'
                           % (name, value))
            raise SystemExit(1)
    if not isinstance(publish_tf, bool):
        rospy.logfatal('pose_conv: parameter ~publish_tf must be a bool, got %r' % (publish_tf,))
        raise SystemExit(1)
    PoseConv(frame_id, child, publish_tf)
    rospy.loginfo('pose_conv: %spose -> %srobot_pose (frame %s)%s'
                  % (rospy.get_namespace(), rospy.get_namespace(), frame_id,
                     ', tf %s -> %s' % (frame_id, child) if publish_tf else ''))
    rospy.spin()
