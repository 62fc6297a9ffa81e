"""The quadratic programs of the safety filters: min 1/2 x'Px + q'x s.t. Gx <= h, with cvxopt
(the central filter's solver) or scipy's SLSQP (a second opinion, and the cost comparison of
bench/safety.py), and ``nearest_2d``, the exact solution of the per-robot filter's QP in its two
variables (no iterations: the nearest of a handful of candidate points). ROS-free."""
import math

import numpy as np


def solve_cvxopt(p, q, g, h):
    """min 1/2 x'Px + q'x s.t. Gx <= h; None when infeasible or not solved."""
    from cvxopt import matrix, solvers
    solvers.options['show_progress'] = False
    try:
        sol = solvers.qp(matrix(p), matrix(q), matrix(g), matrix(h))
    except (ValueError, ArithmeticError):
        return None
    x = None if sol['x'] is None else np.array(sol['x']).ravel()
    if sol['status'] != 'optimal':
        # 'unknown': cvxopt stopped at its iteration limit (seen on two robots by a wall, with
        # u = 0 feasible). Its last iterate is taken when it is feasible.
        if x is None or not np.all(np.isfinite(x)) or (np.asarray(g) @ x - np.asarray(h)).max() > 1e-7:
            return None
    return x


def solve_scipy(p, q, g, h):
    """The same QP with scipy's SLSQP (kept for the cost comparison in bench/safety.py)."""
    from scipy.optimize import minimize
    x0 = np.zeros(len(q))
    res = minimize(lambda x: 0.5 * x @ p @ x + q @ x, x0, jac=lambda x: p @ x + q, method='SLSQP',
                   constraints=[dict(type='ineq', fun=lambda x: h - g @ x, jac=lambda x: -g)],
                   options=dict(maxiter=200, ftol=1e-10))
    if not res.success or (g @ res.x - h).max() > 1e-6:
        return None
    return res.x


SOLVERS = dict(cvxopt=solve_cvxopt, scipy=solve_scipy)


def nearest(u_nom, g, b, solver=solve_cvxopt):
    """The stacked velocities x closest to u_nom (sum of squares) with G x <= b, or None when
    infeasible; a cvxopt failure gets a second opinion from SLSQP."""
    m = len(u_nom)
    p, q = 2.0 * np.eye(m), -2.0 * np.asarray(u_nom, float)
    x = solver(p, q, g, b)
    if x is None and solver is not solve_scipy:
        x = solve_scipy(p, q, g, b)
    return x


def nearest_2d(u0, g, b, tol=1e-9):
    """The point x of the plane closest to ``u0`` with G x <= b (G (m, 2)), exactly, or None
    when there is none.

    The optimum of a strictly convex QP in two variables has 0, 1 or 2 independent active
    constraints: it is ``u0`` itself, the projection of ``u0`` onto one constraint's line, or
    the crossing of two lines; and when ``u0`` is infeasible, one of the constraints whose
    multiplier is positive there is one that ``u0`` violates (otherwise ``u0`` would meet the
    problem of those constraints alone, whose optimum the point is). So the candidates are the
    projections onto the violated rows and the crossings of a violated row with any other (v
    violated rows of m: v + v (m - 1) - v (v - 1) / 2 points, against m + m (m - 1) / 2 for
    every pair), and the nearest feasible one is the optimum: the projections are tried first,
    nearest first, and then only the crossings nearer than the best so far (a crossing is at
    least as far from ``u0`` as each of its two lines). A row is met within ``tol`` times its
    scale. No iterations, so no iteration limit: cvxopt's interior
    point stopped 'unknown' on two robots by a wall (see solve_cvxopt), and costs far more per
    call (doc/measurements.md has the side-by-side figures)."""
    u0 = np.asarray(u0, float).reshape(2)
    rows = [(gx, gy, bb) for (gx, gy), bb in zip(np.asarray(g, float).reshape(-1, 2).tolist(),
                                                  np.asarray(b, float).reshape(-1).tolist())]
    x = nearest_rows(float(u0[0]), float(u0[1]), rows, tol)
    return None if x is None else np.array(x)


def nearest_rows(ux, uy, rows, tol=1e-9):
    """``nearest_2d`` in floats: the point (x, y) closest to (ux, uy) with gx x + gy y <= b for
    every row (gx, gy, b) of the list ``rows``, or None. The per-robot filter builds its handful
    of rows (the caps, a wall or two, the neighbours in range) as floats, where numpy's cost per
    call on arrays this small was most of the time."""
    viol = [gx * ux + gy * uy > bb + tol * (1.0 + abs(bb)) for gx, gy, bb in rows]
    if not any(viol):
        return ux, uy
    kept, kept_viol = [], []
    for (gx, gy, bb), bad in zip(rows, viol):
        n2 = gx * gx + gy * gy
        if n2 <= 1e-24:
            if bb < -tol:                    # 0 <= b with b < 0: no point at all
                return None
            continue
        kept.append((gx, gy, bb, n2))
        kept_viol.append(bad)
    # the nearest feasible candidate: first the projections, by distance; then only the crossings
    # that can be nearer than the best found (a crossing is on both its lines, so it is at least
    # as far from u0 as either line is)
    line = [abs(gx * ux + gy * uy - bb) / math.sqrt(n2) for gx, gy, bb, n2 in kept]
    best, best_d = None, math.inf
    proj = []
    for a, (ga, ha, ba, na) in enumerate(kept):
        if kept_viol[a]:
            t = (ga * ux + ha * uy - ba) / na
            proj.append((line[a] ** 2, ux - t * ga, uy - t * ha))
    for d, x, y in sorted(proj):
        if _meets(kept, x, y, tol):
            best, best_d = (x, y), d
            break
    cross = []
    for a in range(len(kept)):
        if not kept_viol[a] or line[a] ** 2 >= best_d:
            continue
        for c in range(len(kept)):
            if c == a or (kept_viol[c] and c < a) or line[c] ** 2 >= best_d:
                continue
            (gi, hi, bi, ni), (gj, hj, bj, nj) = (kept[a], kept[c]) if a < c else (kept[c], kept[a])
            det = gi * hj - hi * gj
            if abs(det) > 1e-12 * math.sqrt(ni * nj):
                x, y = (bi * hj - bj * hi) / det, (gi * bj - gj * bi) / det
                d = (x - ux) ** 2 + (y - uy) ** 2
                if d < best_d:
                    cross.append((d, x, y))
    for d, x, y in sorted(cross):
        if _meets(kept, x, y, tol):
            best = (x, y)
            break
    return best


def _meets(rows, x, y, tol):
    """Whether (x, y) meets every row (gx, gy, b, |g|^2) within ``tol`` times its scale."""
    big = max(abs(x), abs(y))
    return all(gx * x + gy * y - bb <= tol * (1.0 + abs(bb) + math.sqrt(n2) * big) for gx, gy, bb, n2 in rows)
