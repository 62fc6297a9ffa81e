"""Which input positions produced a set of goals: equation (1) run backwards, ROS-free.

Equation (1) is affine in the positions, G = M P + c with M = (1 - h) I + h D^-1 A and
c = h D^-1 (R b) (an anchor, d_i = 0, has row e_i of M and c_i = 0). When M is invertible the
positions a node used for one update are P = M^-1 (G - c): if they are poses that were really
sent to it, the node computed equation (1) on them. A node with another h or another formation
gives positions that match no pose sent, to any tolerance worth the name.
"""
import numpy as np

from formation_stabilization import algorithm


def affine_form(a, z, h, r):
    """(M, c) of equation (1) for adjacency a, shape z, rate h and rotation r."""
    a = np.asarray(a, float)
    n = a.shape[0]
    d = a.sum(axis=1)
    inv = np.divide(1.0, d, out=np.zeros_like(d), where=d > 0)
    m = (1.0 - h) * np.eye(n) + h * inv[:, None] * a
    anchored = d == 0
    m[anchored] = np.eye(n)[anchored]
    rb = algorithm.b_matrix(a, z) @ np.asarray(r, float).T
    c = h * inv[:, None] * rb
    return m, c


def implied_positions(goals, m, c):
    """The positions P with M P + c = goals (None when M is singular)."""
    try:
        return np.linalg.solve(m, np.asarray(goals, float) - c)
    except np.linalg.LinAlgError:
        return None


def nearest_distance(point, history):
    """Distance from a 2-D point to the nearest row of history (inf when empty)."""
    if len(history) == 0:
        return float('inf')
    return float(np.min(np.hypot(*(np.asarray(history, float) - point).T)))


def explain(goals, candidates, histories, tol=1e-6):
    """Finds which candidate (M, c, label) explains the goals with real input poses.

    Returns (label, worst) for the first candidate whose implied positions are each within
    ``tol`` of a pose in that agent's history, else (None, best worst distance)."""
    best = float('inf')
    for m, c, label in candidates:
        p = implied_positions(goals, m, c)
        if p is None:
            continue
        worst = max(nearest_distance(p[i], histories[i]) for i in range(len(p)))
        if worst <= tol:
            return label, worst
        best = min(best, worst)
    return None, best
