"""ROS-free reading and checking of first_turn_then_move's parameters, wherever they live (the
node's private namespace, or /<agent>/first_turn_then_move/ for the one-process robot_nodes)."""
import math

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
    problems = validate_params(params)
    for name, value in (('rate', rate), ('timeout', timeout)):
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            problems.append((name, 'must be a number, got %r' % (value,)))
        elif not (math.isfinite(value) and value > 0):
            problems.append((name, 'must be finite and > 0, got %r' % (value,)))
    if not isinstance(frame_id, str) or not frame_name(frame_id):
        problems.append(('frame_id', 'must be a non-empty frame name, got %r' % (frame_id,)))
    workspace = get('workspace', None)
    if workspace is not None:
        ok = (isinstance(workspace, list) and len(workspace) == 4
              and all(isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) for v in workspace)
              and workspace[0] < workspace[2] and workspace[1] < workspace[3])
        if not ok:
            problems.append(('workspace', 'must be [xmin, ymin, xmax, ymax] with finite numbers, '
                             'xmin < xmax and ymin < ymax, got %r' % (workspace,)))
    problems = [(prefix + name, reason) for name, reason in problems]
    if problems:
        return None, problems, []
    warnings = []
    if params['angular_gain'] / rate >= 2.0:
        warnings.append('%sangular_gain / %srate = %.2f >= 2: the sampled heading loop overshoots '
                        'and may oscillate' % (prefix, prefix, params['angular_gain'] / rate))
    return (params, float(rate), float(timeout), frame_id, workspace), [], warnings
