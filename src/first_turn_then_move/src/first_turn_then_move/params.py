"""ROS-free reading and checking of first_turn_then_move's parameters, wherever they live (the
node's private namespace, or /<agent>/first_turn_then_move/ for the one-process robot_nodes)."""
from formation_common import params as checks

from first_turn_then_move.control import DEFAULTS, validate_params


def frame_name(name):
    """tf2 drops a leading slash from frame names: both spellings are the same frame."""
    return name.lstrip('/')


def check_params(get, prefix='~'):
    """Read one controller's parameters with ``get(name, default)`` (names without prefix,
    ``rospy.get_param('~' + name, default)`` in the node) and check them.

    Returns (values, problems, warnings): values = (params, rate, timeout, frame_id, workspace),
    None when there are problems; problems = [(prefix + name, reason)] for every bad one;
    warnings = texts to log (a sampled heading loop that may oscillate)."""
    params = {name: get(name, default) for name, default in DEFAULTS.items()}
    rate = get('rate', 20.0)
    timeout = get('timeout', 1.0)
    frame_id = get('frame_id', 'world')
    workspace = get('workspace', None)
    problems = checks.named(prefix, validate_params(params)
                            + checks.positive_numbers({'rate': rate, 'timeout': timeout})
                            + [('frame_id', checks.frame(frame_id)),
                               ('workspace', None if workspace is None else checks.workspace(workspace))])
    if problems:
        return None, problems, []
    warnings = []
    if params['angular_gain'] / rate >= 2.0:
        warnings.append('%sangular_gain / %srate = %.2f >= 2: the sampled heading loop overshoots '
                        'and may oscillate' % (prefix, prefix, params['angular_gain'] / rate))
    return (params, float(rate), float(timeout), frame_id, workspace), [], warnings
