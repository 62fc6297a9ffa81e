"""Validation of a formation configuration (the node's private parameters), ROS-free.

Every refusal raises ConfigError naming the parameter and the reason, so the node can report
it in one line and exit; a half-configured formation node never starts.
"""
import math
import re
from dataclasses import dataclass, field

import numpy as np

from . import algorithm

DEFAULTS = {'h': 0.25, 'theta': 0.0, 'rate': 10.0, 'reached_tolerance': 0.1,
            'stale_timeout': 2.0, 'frame_id': 'world', 'workspace': None}
REQUIRED = ('agents', 'adjacency', 'formations', 'formation')
_NAME = re.compile(r'^[A-Za-z][A-Za-z0-9_]*$')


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
    anchors: list = field(default_factory=list)

    @property
    def n(self):
        return len(self.agents)


def _is_number(v):
    return isinstance(v, (int, float, np.integer, np.floating)) and not isinstance(v, (bool, np.bool_))


def number(param, value, low=None, high=None, low_open=True, high_open=True):
    """A finite real number, optionally inside (low, high); refuses bools and strings."""
    if not _is_number(value):
        raise ConfigError(param, 'must be a number, got %r' % (value,))
    value = float(value)
    if not math.isfinite(value):
        raise ConfigError(param, 'must be finite, got %r' % value)
    if low is not None and (value <= low if low_open else value < low):
        raise ConfigError(param, 'must be %s %g, got %g' % ('>' if low_open else '>=', low, value))
    if high is not None and (value >= high if high_open else value > high):
        raise ConfigError(param, 'must be %s %g, got %g' % ('<' if high_open else '<=', high, value))
    return value


def matrix(param, value, rows=None, cols=None):
    """A rectangular list of lists of finite numbers, as a float array of the given shape."""
    if not isinstance(value, (list, tuple)) or not value:
        raise ConfigError(param, 'must be a non-empty list of rows, got %r' % (value,))
    out = []
    for i, row in enumerate(value):
        if not isinstance(row, (list, tuple)):
            raise ConfigError(param, 'row %d must be a list, got %r' % (i, row))
        for j, v in enumerate(row):
            if not _is_number(v):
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
    if not isinstance(value, (list, tuple)) or not value:
        raise ConfigError('agents', 'must be a non-empty list of names, got %r' % (value,))
    for v in value:
        if not isinstance(v, str) or not _NAME.match(v):
            raise ConfigError('agents', '%r is not a valid ROS name (letter, then letters, digits, _)' % (v,))
    dup = sorted({v for v in value if list(value).count(v) > 1})
    if dup:
        raise ConfigError('agents', 'duplicate names %s' % dup)
    return list(value)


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
    if not isinstance(ws, (list, tuple)) or len(ws) != 4:
        raise ConfigError('workspace', 'must be [xmin, ymin, xmax, ymax], got %r' % (ws,))
    ws = tuple(number('workspace', v) for v in ws)
    if not (ws[0] < ws[2] and ws[1] < ws[3]):
        raise ConfigError('workspace', 'needs xmin < xmax and ymin < ymax, got %r' % (list(ws),))
    return ws


def formation_shape(param, value, n, dim=None):
    return matrix(param, value, rows=n, cols=dim)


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
    frame = get['frame_id']
    if not isinstance(frame, str) or not frame:
        raise ConfigError('frame_id', 'must be a non-empty string, got %r' % (frame,))
    ws = workspace(get['workspace'])
    return Config(
        agents=agents, workspace=ws, adjacency=a, formations=shapes, formation=active,
        h=number('h', get['h'], 0.0, 1.0),
        theta=number('theta', get['theta']),
        rate=number('rate', get['rate'], 0.0),
        reached_tolerance=number('reached_tolerance', get['reached_tolerance'], 0.0),
        stale_timeout=number('stale_timeout', get['stale_timeout'], 0.0),
        frame_id=frame,
        anchors=[agents[i] for i in np.flatnonzero(algorithm.out_degrees(a) == 0)])
