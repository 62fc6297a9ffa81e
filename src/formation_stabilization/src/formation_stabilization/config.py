"""Validation of a formation configuration (the node's private parameters), ROS-free.

Every refusal raises ConfigError naming the parameter and the reason, so the node can report
it in one line and exit; a half-configured formation node never starts. The checks of single
values (numbers, names, frames, the workspace) are formation_common.params', shared with the
robot-side packages; this module adds the formation's own (matrices, the graph, formations)
and what the formation node and the coordinator refuse at run time (service requests, poses).
"""
import math
from dataclasses import dataclass, field

import numpy as np
from formation_common import params as checks

from . import algorithm

DEFAULTS = {'h': 0.25, 'theta': 0.0, 'rate': 10.0, 'reached_tolerance': 0.1,
            'stale_timeout': 2.0, 'frame_id': 'world', 'workspace': None,
            'safety_distance': 0.0,     # m the robots' safety filter keeps; 0: none (no spacing check)
            'robot_poses': '',          # a TeamPoses topic of every robot_pose (robot_nodes'); '': one each
            'team_goals': ''}           # lockstep: a TeamPoses answer to each robot_poses (robot_nodes'); '': none
REQUIRED = ('agents', 'adjacency', 'formations', 'formation')
KNOWN = REQUIRED + tuple(DEFAULTS)      # every parameter the formation node reads


class ConfigError(ValueError):
    """A configuration value that the formation node refuses."""

    def __init__(self, param, reason):
        super().__init__('~%s: %s' % (param, reason))
        self.param = param
        self.reason = reason


@dataclass
class Config:
    agents: list
    adjacency: np.ndarray             # or scipy.sparse CSR, when given sparse
    formations: dict
    formation: str
    h: float = DEFAULTS['h']
    theta: float = DEFAULTS['theta']
    rate: float = DEFAULTS['rate']
    reached_tolerance: float = DEFAULTS['reached_tolerance']
    stale_timeout: float = DEFAULTS['stale_timeout']
    frame_id: str = DEFAULTS['frame_id']
    workspace: tuple = None           # (xmin, ymin, xmax, ymax) or None
    safety_distance: float = 0.0      # m between centres the robots' filter keeps, 0: no filter
    robot_poses: str = ''             # TeamPoses topic with every robot_pose; '': <agent>/robot_pose each
    team_goals: str = ''              # lockstep: every update's goals in one TeamPoses answering each robot_poses
    anchors: list = field(default_factory=list)
    warnings: list = field(default_factory=list)   # what start-up logs: slots the filter crowds

    @property
    def n(self):
        return len(self.agents)


def need(param, reason):
    """Raises ConfigError(param, reason) for a reason (a formation_common.params check's
    refusal); nothing for None."""
    if reason is not None:
        raise ConfigError(param, reason)


def number(param, value, **bounds):
    """``value`` as a float: a finite real number (not a bool, not a string) within ``bounds``,
    formation_common.params.number's (above=, at_least=, below=, at_most=)."""
    need(param, checks.number(value, **bounds))
    return float(value)


def matrix(param, value, rows=None, cols=None):
    """A rectangular list of lists of finite numbers, as a float array of the given shape."""
    if not isinstance(value, (list, tuple)) or not value:
        raise ConfigError(param, 'must be a non-empty list of rows, got %r' % (value,))
    out = []
    for i, row in enumerate(value):
        if not isinstance(row, (list, tuple)):
            raise ConfigError(param, 'row %d must be a list, got %r' % (i, row))
        for j, v in enumerate(row):
            if not checks.is_number(v):
                raise ConfigError(param, 'entry [%d][%d] is not a number: %r' % (i, j, v))
            if not math.isfinite(float(v)):
                raise ConfigError(param, 'entry [%d][%d] is not finite: %r' % (i, j, v))
        out.append([float(v) for v in row])
    widths = {len(r) for r in out}
    if len(widths) != 1:
        raise ConfigError(param, 'rows have different lengths %s' % sorted(widths))
    m = np.array(out, dtype=float)
    if rows is not None and m.shape[0] != rows:
        raise ConfigError(param, 'has %d rows, expected %d (one per agent)' % (m.shape[0], rows))
    if cols is not None and m.shape[1] != cols:
        raise ConfigError(param, 'has %d columns, expected %d' % (m.shape[1], cols))
    if m.shape[1] == 0:
        raise ConfigError(param, 'has empty rows')
    return m


def agent_names(value):
    """~agents: a non-empty list of distinct ROS base names."""
    need('agents', checks.names(value))
    return list(value)


def frame_id(value):
    """~frame_id: a non-empty frame name."""
    need('frame_id', checks.frame(value))
    return value


def adjacency(value, n):
    """The n x n weights: nested lists (a dense float array back) or a scipy.sparse matrix (CSR
    back, checked in O(n + edges)); the same refusals, with the same messages, for both."""
    if algorithm.is_sparse(value):
        return _sparse_adjacency(value, n)
    a = matrix('adjacency', value, rows=n, cols=n)
    neg = np.argwhere(a < 0)
    if neg.size:
        i, j = neg[0]
        raise ConfigError('adjacency', 'weights must be >= 0, entry [%d][%d] is %g' % (i, j, a[i, j]))
    diag = np.flatnonzero(np.diag(a) != 0)
    if diag.size:
        i = diag[0]
        raise ConfigError('adjacency', 'diagonal must be 0 (no self-loops), entry [%d][%d] is %g' % (i, i, a[i, i]))
    _check_reachable(a)
    return a


def _check_reachable(a):
    if not algorithm.globally_reachable_nodes(a):
        raise ConfigError('adjacency', 'the graph has no globally reachable node (a node every agent '
                          'reaches along edges i->j with a_ij > 0), so convergence to the formation '
                          'is not guaranteed')


def _sparse_adjacency(value, n):
    rows, cols = value.shape
    if rows != n:
        raise ConfigError('adjacency', 'has %d rows, expected %d (one per agent)' % (rows, n))
    if cols != n:
        raise ConfigError('adjacency', 'has %d columns, expected %d' % (cols, n))
    if value.dtype.kind not in 'iuf':
        raise ConfigError('adjacency', 'entries must be real numbers, got dtype %s' % value.dtype)
    a = value.tocsr().astype(float)     # a copy: the caller's matrix is left as it was
    a.sum_duplicates()                  # canonical: sorted, so data runs in row-major order
    row = np.repeat(np.arange(n), np.diff(a.indptr))

    def first(mask):                    # (i, j, value) of the first flagged entry, row-major
        k = np.flatnonzero(mask)
        return (int(row[k[0]]), int(a.indices[k[0]]), float(a.data[k[0]])) if k.size else None

    bad = first(~np.isfinite(a.data))
    if bad:
        raise ConfigError('adjacency', 'entry [%d][%d] is not finite: %r' % bad)
    bad = first(a.data < 0)
    if bad:
        raise ConfigError('adjacency', 'weights must be >= 0, entry [%d][%d] is %g' % bad)
    bad = first((row == a.indices) & (a.data != 0))
    if bad:
        raise ConfigError('adjacency', 'diagonal must be 0 (no self-loops), entry [%d][%d] is %g' % bad)
    a.eliminate_zeros()                 # a stored 0 is no edge
    _check_reachable(a)
    return a


def workspace(ws):
    """``[xmin, ymin, xmax, ymax]`` as a tuple of floats, or None for None."""
    if ws is None:
        return None
    need('workspace', checks.workspace(ws))
    return tuple(float(v) for v in ws)


def formation_shape(param, value, n, dim=None):
    return matrix(param, value, rows=n, cols=dim)


# m from a robot's centre to a wall at which a robot can reach its slot from any side and turn
# there: a robot's radius (0.25 m, formation_safety's default wall_margin, half the default
# safety distance) plus twice the filter's look-ahead (0.1 m), since the filter keeps the
# look-ahead point wall_margin + look_ahead from every wall. A slot nearer a wall than this is one
# a filtered robot cannot hold: the goals are clamped this far in, and a formation that does not
# fit with it is refused.
WALL_MARGIN = 0.45
FIT_STEPS = 720     # rotations tried, 0.25 degree apart (a box turned by 180 degrees is the same)


def clamp_goals(goals, ws, margin=WALL_MARGIN):
    """Goals (n x 2, or one (2,)) clamped into the arena ``ws`` less ``margin`` from each wall
    (unchanged for None): a goal nearer a wall is one the robot cannot hold, and a formation whose
    slots lie beyond the margin moves off the wall this way (the clamped robots' positions pull
    the centroid of the next goals inward) instead of holding robots against it for ever."""
    if ws is None:
        return goals
    g = np.array(goals, float)
    lo = np.array([ws[0], ws[1]], float) + margin
    hi = np.maximum(np.array([ws[2], ws[3]], float) - margin, lo)
    return np.minimum(np.maximum(g, lo), hi)


def clamp_warning(what, ws, margin=WALL_MARGIN):
    """The warning of a node that clamped a goal: ``what`` names the goals ('goals of turtle1 lie',
    'turtle1: goal'), ``ws`` the workspace."""
    return ('%s outside the workspace %s or within %.2f m of a wall: clamped %.2f m inside (the formation '
            'does not fit there)' % (what, list(ws), margin, margin))


def fit_problem(z, ws, margin=WALL_MARGIN):
    """None when the planar formation ``z`` (n x 2) fits the arena ``ws`` at some rotation, each
    slot ``margin`` or more from every wall (the formation may be put anywhere: equation (1) is
    translation-free), else why, with the sizes. A formation that fits no rotation is one the
    robots can never hold: the goals would be clamped to the walls for ever."""
    if ws is None or z.shape[1] != 2 or len(z) < 2:
        return None
    room_w, room_h = ws[2] - ws[0] - 2 * margin, ws[3] - ws[1] - 2 * margin
    th = np.pi * np.arange(FIT_STEPS) / FIT_STEPS
    c, s = np.cos(th)[:, None], np.sin(th)[:, None]
    x, y = c * z[:, 0] - s * z[:, 1], s * z[:, 0] + c * z[:, 1]          # every rotation at once
    w, h = np.ptp(x, axis=1), np.ptp(y, axis=1)
    if np.any((w <= room_w + 1e-9) & (h <= room_h + 1e-9)):
        return None
    k = int(np.argmin(np.maximum(w / max(room_w, 1e-9), h / max(room_h, 1e-9))))
    return ('does not fit the arena at any rotation: %.2f m x %.2f m at its best (%.1f deg), but the '
            'workspace %.2f m x %.2f m leaves %.2f m x %.2f m with %.2f m from each wall'
            % (w[k], h[k], np.degrees(th[k]), ws[2] - ws[0], ws[3] - ws[1], room_w, room_h, margin))


def closest_slots(z):
    """(distance, i, j) of the two closest slots of the formation ``z`` (n x d, n >= 2)."""
    from scipy.spatial import cKDTree
    d, k = cKDTree(z).query(z, k=2)
    i = int(np.argmin(d[:, 1]))
    return float(d[i, 1]), min(i, int(k[i, 1])), max(i, int(k[i, 1]))


def spacing_problem(z, agents, safety_distance):
    """(refusal, warning) for the formation ``z`` (n x d) under a safety filter that keeps every
    two robot centres ``safety_distance`` apart (0: no filter, no check); each None or why, with
    the closest two slots and the sizes.

    Two slots closer than the safety distance are a formation the filter can never let the
    robots hold: refused (a 100-turtle circle of radius 3 m has its slots 0.19 m apart, and the
    robots pushed for ever against each other's barriers). Slots under twice the safety distance
    are allowed but crowded: at the filter's default look-ahead (0.1 m) and buffer (0.1 m) its
    barrier is on points 0.8 m apart that swing 0.1 m around each centre as a robot turns, so two
    robots closer than 1.0 m cannot both turn on the spot, and a ring of them is a fence no
    robot passes. Twenty turtles from random starts to a circle (bench/spacing.md, the model):
    slots 0.94 m apart, 0 of 8 starts reached in 120 s with either filter; 1.10 m, 5 of 8 per
    robot (8 central), 3-4x the unfiltered time; 1.25 m, 8 of 8 per robot (7 central)."""
    if safety_distance <= 0.0 or len(z) < 2:
        return None, None
    d, i, j = closest_slots(z)
    pair = 'the slots of %s and %s are %.2f m apart' % (agents[i], agents[j], d)
    if d < safety_distance - 1e-9:
        return ('%s, under the safety distance %.2f m: the safety filter keeps every two robots that '
                'far apart, so they could never hold this formation (spread it, or run without a '
                'filter)' % (pair, safety_distance)), None
    if d < 2.0 * safety_distance - 1e-9:
        return None, ('%s, under twice the safety distance (%.2f m): the filter will not let two robots '
                      'this close both turn on the spot, so reaching this formation may take long or '
                      'stall (spread it to %.2f m)' % (pair, 2.0 * safety_distance, 2.0 * safety_distance))
    return None, None


def flat_formation(positions, n, dim):
    """A formation sent row-major as a flat list (the set_formation service), as an n x dim array."""
    positions = list(positions)
    if len(positions) != n * dim:
        raise ConfigError('positions', 'has %d values, expected %d (%d agents x %d coordinates, row-major)'
                          % (len(positions), n * dim, n, dim))
    rows = [positions[i * dim:(i + 1) * dim] for i in range(n)]
    return matrix('positions', rows, rows=n, cols=dim)


def from_params(params, dim=None):
    """Validates the node's private parameters (a dict without the leading '~').

    ``dim`` fixes the dimension of every formation (the ROS node works in the plane, dim=2);
    with None every formation must merely have the same dimension. ``adjacency`` may be n x n
    lists (as ROS parameters are) or a scipy.sparse matrix: the Config then holds it as CSR.
    """
    for key in REQUIRED:
        if key not in params:
            raise ConfigError(key, 'missing (required parameter)')
    agents = agent_names(params['agents'])
    n = len(agents)
    a = adjacency(params['adjacency'], n)
    forms = params['formations']
    if not isinstance(forms, dict) or not forms:
        raise ConfigError('formations', 'must be a non-empty map of name -> %d x d coordinates, got %r' % (n, forms))
    shapes = {}
    for name, z in forms.items():
        shapes[str(name)] = formation_shape('formations/%s' % name, z, n, dim)
    dims = {z.shape[1] for z in shapes.values()}
    if len(dims) != 1:
        raise ConfigError('formations', 'formations have different dimensions %s' % sorted(dims))
    active = params['formation']
    if not isinstance(active, str) or active not in shapes:
        raise ConfigError('formation', 'unknown formation %r (known: %s)' % (active, ', '.join(sorted(shapes))))
    get = {k: params.get(k, DEFAULTS[k]) for k in DEFAULTS}
    frame = frame_id(get['frame_id'])
    ws = workspace(get['workspace'])
    distance = number('safety_distance', get['safety_distance'], at_least=0.0)
    batch = get['robot_poses']
    need('robot_poses', checks.optional_topic(batch))
    answers = get['team_goals']
    need('team_goals', checks.optional_topic(answers))
    if answers and not batch:
        raise ConfigError('team_goals', 'the lockstep answers each ~robot_poses message: needs ~robot_poses set')
    warnings = []
    for name, z in shapes.items():
        why = fit_problem(z, ws)
        if why:
            raise ConfigError('formations/%s' % name, why)
        why, warn = spacing_problem(z, agents, distance)
        if why:
            raise ConfigError('formations/%s' % name, why)
        if warn:
            warnings.append('formation %r: %s' % (name, warn))
    return Config(
        agents=agents, workspace=ws, adjacency=a, formations=shapes, formation=active,
        h=number('h', get['h'], above=0.0, below=1.0),
        theta=number('theta', get['theta']),
        rate=number('rate', get['rate'], above=0.0),
        reached_tolerance=number('reached_tolerance', get['reached_tolerance'], above=0.0),
        stale_timeout=number('stale_timeout', get['stale_timeout'], above=0.0),
        frame_id=frame, safety_distance=distance, robot_poses=batch, team_goals=answers, warnings=warnings,
        anchors=[agents[i] for i in np.flatnonzero(algorithm.out_degrees(a) == 0)])


# --- what the formation node and the coordinator refuse at run time -----------------------
def _request(field_reason):
    """A refusal of a service request: 'positions: has 1 values, ...' (a request field, not a
    parameter: no '~')."""
    return str(field_reason).lstrip('~')


def requested_formation(cfg, name, positions, dim):
    """What a set_formation request (``name``, ``positions``) asks of a ``Config``: returns
    ((name, Z*), None), with ``name`` one of ``cfg.formations`` or, when empty, 'custom' and the
    row-major ``positions`` as n x dim; or (None, why) naming the request field refused. A custom
    formation is refused as a configured one would be: one that does not fit the arena, or whose
    slots are closer than the safety distance (crowded ones are the caller's to warn of:
    spacing_problem)."""
    try:
        if name:
            if name not in cfg.formations:
                raise ConfigError('name', 'unknown formation %r (known: %s)'
                                  % (name, ', '.join(sorted(cfg.formations))))
            return (name, cfg.formations[name]), None
        z = flat_formation(positions, cfg.n, dim)
        why = fit_problem(z, cfg.workspace)
        if why:
            raise ConfigError('positions', why)
        why = spacing_problem(z, cfg.agents, cfg.safety_distance)[0]
        if why:
            raise ConfigError('positions', why)
        return ('custom', z), None
    except ConfigError as e:
        return None, _request(e)


def requested_rotation(theta):
    """What a set_rotation request asks: (theta as a float, None), or (None, why) when it is
    not a finite number."""
    try:
        return number('theta', theta), None
    except ConfigError as e:
        return None, _request(e)


POSE_FAULTS = ('non-finite', 'workspace', 'frame')   # the kinds of pose_problem


def pose_problem(x, y, frame, expected_frame, ws):
    """Why a robot pose (position x, y in ``frame``) is to be ignored by a node configured with
    ``expected_frame`` and workspace ``ws`` (None: none): (kind, phrase), the kind one of
    POSE_FAULTS (for throttling each kind of warning on its own); None when it is usable."""
    if not (math.isfinite(x) and math.isfinite(y)):
        return 'non-finite', 'a non-finite position (%r, %r)' % (x, y)
    if ws is not None and not (ws[0] <= x <= ws[2] and ws[1] <= y <= ws[3]):
        return 'workspace', '(%.3f, %.3f): outside the workspace %s' % (x, y, list(ws))
    if frame != expected_frame:
        return 'frame', 'frame %r: expected %r' % (frame, expected_frame)
    return None
