"""ROS-free reading and checking of pose_conv's parameters, wherever they live (the node's
private namespace, or /<agent>/pose_conv/ for the one-process robot_nodes)."""
from formation_common import params as checks

from pose_conv.conversion import child_frame_from_namespace


def check_params(get, namespace, prefix='~'):
    """The parameters of one pose_conv, read with ``get(name, default)`` (names without prefix)
    in node namespace ``namespace`` ('/turtle2/'). Returns (values, problems): values =
    (frame_id, child_frame_id, publish_tf), None when there are problems; problems = messages
    naming the parameter as ``prefix + name``."""
    frame_id = get('frame_id', 'world')
    child = get('child_frame_id', child_frame_from_namespace(namespace))
    publish_tf = get('publish_tf', True)
    problems = ['parameter %s %s' % named for named in checks.named(prefix, [
        ('frame_id', checks.frame(frame_id)), ('child_frame_id', checks.frame(child)),
        ('publish_tf', checks.boolean(publish_tf))])]
    return (None if problems else (frame_id, child, publish_tf)), problems
