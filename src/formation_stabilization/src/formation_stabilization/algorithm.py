"""The formation-shape stabilization update of J. Cortés (the report's equations 1 and 2), ROS-free.

Agents are rows: positions P (n x d), desired shape Z* (n x d), weights A (n x n, a_ij > 0 when
agent i senses agent j). With D_out = diag(row sums of A) and L = D_out - A:

    b = (L (x) I_d) Z*                       (equation 2; with agents as rows simply b = L Z*)
    p_i <- (1 - h) p_i + (h / d_i) (sum_j a_ij p_j + R b_i)       (equation 1)

The iteration converges from any start to Z* rotated by R and translated, for 0 < h < 1, exactly
when the graph has a globally reachable node (Cortés, Automatica 45(12):2754-2762, 2009).
"""
from typing import NamedTuple

import numpy as np


def rotation_2d(theta):
    """Counter-clockwise rotation of the plane by theta radians."""
    c, s = np.cos(theta), np.sin(theta)
    return np.array([[c, -s], [s, c]])


def out_degrees(a):
    """The diagonal of D_out: each agent's weighted out-degree (row sum of A)."""
    return np.asarray(a, dtype=float).sum(axis=1)


def laplacian(a):
    """L = D_out - A."""
    a = np.asarray(a, dtype=float)
    return np.diag(a.sum(axis=1)) - a


def b_matrix(a, z):
    """Equation (2): b = (L (x) I_d) Z*, computed directly as L Z* with agents as rows."""
    return laplacian(a) @ np.asarray(z, dtype=float)


def update(p, a, b, h, r=None):
    """Equation (1) for every agent at once: the goals P(l+1) for positions P(l).

    ``r`` is the d x d rotation applied to each b_i (identity when None). An agent with no
    neighbours (d_i = 0) holds its position: it anchors the formation.
    """
    p = np.asarray(p, dtype=float)
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    rb = b if r is None else b @ np.asarray(r, dtype=float).T
    d = a.sum(axis=1)
    anchored = d == 0
    scale = np.divide(h, d, out=np.zeros_like(d), where=~anchored)
    new = (1.0 - h) * p + scale[:, None] * (a @ p + rb)
    new[anchored] = p[anchored]
    return new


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
    """Indices of the nodes that every node reaches along directed edges i -> j with a_ij > 0."""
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
    this factor each step asymptotically (exactly, for a symmetric graph)."""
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
