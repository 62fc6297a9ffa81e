"""ROS-free reading and checking of pose_conv's parameters, wherever they live (the node's
private namespace, or /<agent>/pose_conv/ for the one-process robot_nodes)."""
from pose_conv.conversion import child_frame_from_namespace


def check_params(get, namespace, prefix='~'):
    """The parameters of one pose_conv, read with ``get(name, default)`` (names without prefix)
    in node namespace ``namespace`` ('/turtle2/'). Returns (values, problems): values =
    (frame_id, child_frame_id, publish_tf), None when there are problems; problems = messages
    naming the parameter as ``prefix + name``."""
    frame_id = get('frame_id', 'world')
    child = get('child_frame_id', child_frame_from_namespace(namespace))
    publish_tf = get('publish_tf', True)
    problems = []
    for name, value in (('frame_id', frame_id), ('child_frame_id', child)):
        if not isinstance(value, str) or not value.strip('/'):
            problems.append('parameter %s%s must be a non-empty frame name, got %r'
                            % (prefix, name, value))
    if not isinstance(publish_tf, bool):
        problems.append('parameter %spublish_tf must be a bool, got %r' % (prefix, publish_tf))
    return (None if problems else (frame_id, child, publish_tf)), problems
