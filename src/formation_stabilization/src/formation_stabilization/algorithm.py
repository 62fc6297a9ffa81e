"""The formation-shape stabilization update of J. Cortés (the report's equations 1 and 2), ROS-free.

Agents are rows: positions P (n x d), desired shape Z* (n x d), weights A (n x n, a_ij > 0 when
agent i senses agent j). With D_out = diag(row sums of A) and L = D_out - A:

    b = (L (x) I_d) Z*                       (equation 2; with agents as rows simply b = L Z*)
    p_i <- (1 - h) p_i + (h / d_i) (sum_j a_ij p_j + R b_i)       (equation 1)

The iteration converges from any start to Z* rotated by R and translated, for 0 < h < 1, exactly
when the graph has a globally reachable node (Cortés, Automatica 45(12):2754-2762, 2009).

A may be a dense array (or nested lists) or a ``scipy.sparse`` matrix or array: ``update``,
``b_matrix``, ``laplacian``, ``out_degrees`` and ``globally_reachable_nodes`` then cost O(n + edges)
and give the dense results (to rounding). ``use_sparse`` is the rule the node follows to choose.

``agent_b``, ``agent_step`` and ``agent_update`` are the same equations for one agent, from its
neighbours' positions relative to its own (the distributed formation_agent node uses them;
``update`` is their vectorised form, tested equal).
"""
from typing import NamedTuple

import numpy as np

try:
    import scipy.sparse as _sp
    from scipy.sparse.csgraph import connected_components as _components
except ImportError:  # dense only: a sparse A cannot exist without scipy anyway
    _sp = None

# use_sparse: from this many agents, and at most this fraction of the n^2 entries non-zero.
# From bench/algorithm_step.py's crossover table (bench/results.md), on 2 cores: below 200 agents
# a dense step is as fast or faster (scipy's fixed cost per call against a small BLAS product;
# either way a fraction of a millisecond); around 200 they are even or sparse is a little faster;
# from 500 agents sparse wins by several times at densities up to 0.1, and A takes O(edges)
# memory instead of 8 n^2 bytes; at density 0.5 and on the complete graph dense is faster.
SPARSE_MIN_AGENTS = 200
SPARSE_MAX_DENSITY = 0.1
# contraction() of a sparse A makes it dense and takes its whole spectrum, O(n^3): refused above
# this many agents (a dense A is taken as it comes).
SPECTRUM_MAX_AGENTS = 2000


# out_degrees of a sparse A: rows of at most this many weights are summed by a sparse product (a
# few times faster than numpy's reduceat over many short rows; the rounding differs from the
# dense sum's by an ulp or two at most).
_SHORT_ROW = 16


def is_sparse(a):
    """True for a scipy.sparse matrix or array."""
    return _sp is not None and _sp.issparse(a)


def _csr(a):
    """A as CSR float64, without copying when it already is one."""
    if a.format != 'csr' or a.dtype != np.float64:
        a = a.tocsr().astype(np.float64)
    return a


def edge_count(a):
    """Number of edges: the non-zero weights."""
    if is_sparse(a):
        a = _csr(a)
        return int(np.count_nonzero(a.data))
    return int(np.count_nonzero(np.asarray(a, dtype=float)))


def use_sparse(n, edges):
    """The node's rule: a sparse adjacency when the graph is large (n >= SPARSE_MIN_AGENTS) and
    sparse (edges <= SPARSE_MAX_DENSITY * n^2); dense otherwise."""
    return _sp is not None and n >= SPARSE_MIN_AGENTS and edges <= SPARSE_MAX_DENSITY * n * n


def preferred(a):
    """A in the representation ``use_sparse`` picks for it (CSR or a dense float array)."""
    n = a.shape[0] if is_sparse(a) else np.asarray(a).shape[0]
    if use_sparse(n, edge_count(a)):
        return _csr(a) if is_sparse(a) else _sp.csr_matrix(np.asarray(a, dtype=float))
    return a.toarray().astype(float) if is_sparse(a) else np.asarray(a, dtype=float)


def rotation_2d(theta):
    """Counter-clockwise rotation of the plane by theta radians."""
    c, s = np.cos(theta), np.sin(theta)
    return np.array([[c, -s], [s, c]])


def out_degrees(a):
    """The diagonal of D_out: each agent's weighted out-degree (row sum of A)."""
    if is_sparse(a):
        a = _csr(a)
        counts = np.diff(a.indptr)
        if counts.size == 0 or counts.max() <= _SHORT_ROW:
            return a @ np.ones(a.shape[1])
        # Long rows: summed one after the other (as the sparse product does) a row of k weights
        # carries k times the rounding error of numpy's pairwise sum, which a dense row gets.
        full = counts > 0
        d = np.zeros(a.shape[0])          # reduceat cannot sum an empty row: leave those at 0
        d[full] = np.add.reduceat(a.data, a.indptr[:-1][full])
        return d
    return np.asarray(a, dtype=float).sum(axis=1)


def laplacian(a):
    """L = D_out - A (CSR when A is sparse)."""
    if is_sparse(a):
        a = _csr(a)
        return (_sp.diags(out_degrees(a), format='csr') - a).tocsr()
    a = np.asarray(a, dtype=float)
    return np.diag(a.sum(axis=1)) - a


def b_matrix(a, z):
    """Equation (2): b = (L (x) I_d) Z*, computed directly as L Z* = D_out Z* - A Z* with agents
    as rows (the diagonal kept out of the sum, so a dense and a sparse A round alike)."""
    z = np.asarray(z, dtype=float)
    if not is_sparse(a):
        a = np.asarray(a, dtype=float)
    return out_degrees(a)[:, None] * z - a @ z


def update(p, a, b, h, r=None):
    """Equation (1) for every agent at once: the goals P(l+1) for positions P(l).

    ``r`` is the d x d rotation applied to each b_i (identity when None). An agent with no
    neighbours (d_i = 0) holds its position: it anchors the formation.
    """
    p = np.asarray(p, dtype=float)
    if is_sparse(a):
        a = _csr(a)
        ap, d = a @ p, out_degrees(a)
    else:
        a = np.asarray(a, dtype=float)
        ap, d = a @ p, a.sum(axis=1)
    b = np.asarray(b, dtype=float)
    rb = b if r is None else b @ np.asarray(r, dtype=float).T
    anchored = d == 0
    scale = np.divide(h, d, out=np.zeros_like(d), where=~anchored)
    new = ap + rb
    new *= scale[:, None]
    new += (1.0 - h) * p
    if anchored.any():
        new[anchored] = p[anchored]
    return new


def agent_b(z_i, z_neighbours, weights):
    """Agent i's row of equation (2) from what the agent itself knows: its own slot z_i, its
    neighbours' slots {j: z_j} and its weights {j: a_ij}. b_i = sum_j a_ij (z_i - z_j), the
    row i of L Z* (the same value ``b_matrix`` gives, to rounding)."""
    z_i = np.asarray(z_i, dtype=float)
    b = np.zeros_like(z_i)
    for j, w in weights.items():
        b += w * (z_i - np.asarray(z_neighbours[j], dtype=float))
    return b


def agent_step(relative, weights, b_i, h, r=None):
    """Equation (1) for one agent in relative terms: the displacement from p_i to its goal.

    ``relative`` {j: p_j - p_i} holds each neighbour's position relative to agent i (what a
    relative sensor measures), ``weights`` {j: a_ij > 0}, ``b_i`` the agent's row of b. Since
    (1 - h) p_i + (h/d_i)(sum_j a_ij p_j + R b_i) = p_i + (h/d_i)(sum_j a_ij (p_j - p_i) + R b_i),
    the displacement (h/d_i)(sum_j a_ij (p_j - p_i) + R b_i) needs no world frame beyond a
    common orientation (R). An agent with no neighbours (d_i = 0) stays: displacement 0.
    """
    b_i = np.asarray(b_i, dtype=float)
    rb = b_i if r is None else np.asarray(r, dtype=float) @ b_i
    d = 0.0
    s = np.zeros_like(b_i)
    for j, w in weights.items():
        if w:
            d += w
            s += w * np.asarray(relative[j], dtype=float)
    if d == 0.0:
        return np.zeros_like(b_i)
    return (h / d) * (s + rb)


def agent_update(p_i, relative, weights, b_i, h, r=None):
    """Agent i's goal: p_i plus ``agent_step``. Row i of ``update(P, A, b, h, R)`` equals
    ``agent_update(P[i], {j: P[j] - P[i]}, {j: A[i, j]}, b[i], h, R)`` (tested on random graphs)."""
    p_i = np.asarray(p_i, dtype=float)
    return p_i + agent_step(relative, weights, b_i, h, r)


def neighbour_weights(a, i):
    """{j: a_ij} for the j with a_ij > 0: agent i's row of A, what the agent needs to know."""
    if is_sparse(a):
        row = _csr(a)[i]
        return {int(j): float(w) for j, w in zip(row.indices, row.data) if w > 0}
    row = np.asarray(a, dtype=float)[i]
    return {int(j): float(row[j]) for j in np.flatnonzero(row > 0)}


def shape_error(p, z, r=None):
    """RMS over agents of the distance between each agent and its slot in the rotated shape,
    both centred on their centroids (so translation does not count, rotation does)."""
    p = np.asarray(p, dtype=float)
    t = np.asarray(z, dtype=float)
    if r is not None:
        t = t @ np.asarray(r, dtype=float).T
    e = (p - p.mean(axis=0)) - (t - t.mean(axis=0))
    return float(np.sqrt((e ** 2).sum(axis=1).mean()))


def globally_reachable_nodes(a):
    """Indices of the nodes that every node reaches along directed edges i -> j with a_ij > 0.

    O(n + edges): the nodes every node reaches form the graph's one sink strongly connected
    component (a component no edge leaves), when it has exactly one; with two or more sinks
    no node is reached from all.
    """
    if _sp is None:
        return _reachable_by_closure(a)
    g = _csr(a) if is_sparse(a) else _sp.csr_matrix(np.asarray(a, dtype=float))
    g = _sp.csr_matrix((g.data > 0, g.indices, g.indptr), shape=g.shape)
    g.eliminate_zeros()
    count, label = _components(g, directed=True, connection='strong')
    rows = np.repeat(np.arange(g.shape[0]), np.diff(g.indptr))
    crossing = label[rows] != label[g.indices]      # edges from one component to another
    has_exit = np.zeros(count, dtype=bool)
    has_exit[label[rows[crossing]]] = True
    sinks = np.flatnonzero(~has_exit)
    if sinks.size != 1:
        return []
    return [int(j) for j in np.flatnonzero(label == sinks[0])]


def _reachable_by_closure(a):
    """globally_reachable_nodes by dense transitive closure, O(n^3 log n): without scipy."""
    adj = np.asarray(a, dtype=float) > 0
    n = adj.shape[0]
    reach = adj | np.eye(n, dtype=bool)
    while True:  # transitive closure by repeated squaring: at most log2(n) rounds
        nxt = reach | ((reach.astype(np.int64) @ reach.astype(np.int64)) > 0)
        if (nxt == reach).all():
            break
        reach = nxt
    return [int(j) for j in np.flatnonzero(reach.all(axis=0))]


def _iteration_spectrum(a):
    """Eigenvalues kappa of K = D^+ L (the iteration is P <- (I - h K) P + const), with the one
    eigenvalue of the consensus direction (kappa = 0) removed."""
    a = np.asarray(a, dtype=float)
    d = a.sum(axis=1)
    inv = np.divide(1.0, d, out=np.zeros_like(d), where=d > 0)
    k = inv[:, None] * laplacian(a)
    kappa = np.linalg.eigvals(k)
    return np.delete(kappa, int(np.argmin(np.abs(kappa))))


def contraction(a, h):
    """Per-step contraction of the formation error: the spectral radius of the iteration off
    the consensus (translation) direction. Below 1 means convergence; the error shrinks by
    this factor each step asymptotically (exactly, for a symmetric graph).

    Needs every eigenvalue of an n x n matrix, O(n^3): a sparse A is made dense for it, up to
    SPECTRUM_MAX_AGENTS agents (ValueError above)."""
    if is_sparse(a):
        if a.shape[0] > SPECTRUM_MAX_AGENTS:
            raise ValueError('contraction: %d agents, more than SPECTRUM_MAX_AGENTS = %d (a dense '
                             'n x n matrix and its full spectrum)' % (a.shape[0], SPECTRUM_MAX_AGENTS))
        a = a.toarray()
    kappa = _iteration_spectrum(a)
    if kappa.size == 0:
        return 0.0
    return float(np.max(np.abs(1.0 - h * kappa)))


# A usable h to report when the contraction keeps falling up to h -> 1, which (0, 1) excludes.
USABLE_H_BELOW_LIMIT = 0.99
# A minimiser this close to 1 is the limit h -> 1 (the search ends within its tol of it).
LIMIT_TOL = 1e-6


class BestH(NamedTuple):
    """What ``optimal_h`` found.

    h         the h in (0, 1) to use: the minimiser of the contraction, or, when ``at_limit``,
              USABLE_H_BELOW_LIMIT
    rho       contraction(a, h) at that h
    at_limit  True when the contraction keeps falling as h -> 1: the best h is at the limit, which
              is not allowed, and no h in (0, 1) reaches ``rho_inf``
    rho_inf   the infimum of the contraction over (0, 1): rho itself unless at_limit, else its
              limit as h -> 1
    """
    h: float
    rho: float
    at_limit: bool
    rho_inf: float

    def describe(self):
        """One phrase for a log line."""
        if not self.at_limit:
            return 'best h=%.3f gives %.3f' % (self.h, self.rho)
        return ('best h is at the limit h -> 1, which is not allowed: the contraction falls '
                'towards %.3f there; h=%g gives %.3f' % (self.rho_inf, self.h, self.rho))


def optimal_h(a, tol=1e-12):
    """The h in (0, 1) that minimises ``contraction(a, h)``, and that contraction, as a BestH.

    The contraction is a maximum of |1 - h kappa_k|, each convex in h, so it is convex and a
    ternary search finds its minimum on [0, 1]. When that minimum is at h = 1, the end (0, 1)
    excludes (the contraction still falls as h -> 1; for a real spectrum, when the eigenvalues
    mu of D^-1 A have mu_2 + mu_n >= 0, so that h* = 2 / (2 - mu_2 - mu_n) >= 1, as for the
    3-regular edge graph of the truncated icosahedron), the result says so (``at_limit``) and gives the infimum and the contraction
    at USABLE_H_BELOW_LIMIT instead of an h that is not allowed.
    """
    kappa = _iteration_spectrum(a)
    if kappa.size == 0:
        return BestH(0.5, 0.0, False, 0.0)

    def rho(h):
        return float(np.max(np.abs(1.0 - h * kappa)))

    lo, hi = 0.0, 1.0
    while hi - lo > tol:
        m1, m2 = lo + (hi - lo) / 3, hi - (hi - lo) / 3
        if rho(m1) <= rho(m2):
            hi = m2
        else:
            lo = m1
    h = (lo + hi) / 2
    if 1.0 - h < LIMIT_TOL:
        return BestH(USABLE_H_BELOW_LIMIT, rho(USABLE_H_BELOW_LIMIT), True, rho(1.0))
    return BestH(h, rho(h), False, rho(h))


def iterate(p, a, z, h, r=None, tol=1e-6, max_steps=100000):
    """Apply equation (1) from P until the shape error is below ``tol``; returns (P, steps)."""
    b = b_matrix(a, z)
    p = np.asarray(p, dtype=float)
    for step in range(max_steps + 1):
        if shape_error(p, z, r) < tol:
            return p, step
        p = update(p, a, b, h, r)
    return p, None
