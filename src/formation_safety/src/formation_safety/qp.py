"""The quadratic programs of the safety filters: min 1/2 x'Px + q'x s.t. Gx <= h, with cvxopt
(the central filter's solver) or scipy's SLSQP (a second opinion, and the cost comparison of
bench/safety.py), and ``nearest_2d``, the exact solution of the per-robot filter's QP in its two
variables (no iterations: the nearest of a handful of candidate points). ROS-free."""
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
    the crossing of two lines. Every such candidate is computed at once (m projections,
    m (m - 1) / 2 crossings) and the nearest feasible one is the optimum. A row is met within
    ``tol`` times its scale. No iterations, so no iteration limit: cvxopt's interior point
    stopped 'unknown' on two robots by a wall (see solve_cvxopt), and costs far more per call
    (doc/measurements.md has the side-by-side figures)."""
    u0 = np.asarray(u0, float).reshape(2)
    g = np.asarray(g, float).reshape(-1, 2)
    b = np.asarray(b, float).reshape(-1)
    if len(b) == 0 or (g @ u0 <= b + tol * (1.0 + np.abs(b))).all():
        return u0.copy()
    n2 = (g * g).sum(axis=1)
    zero = n2 <= 1e-24
    if (b[zero] < -tol).any():                # 0 <= b with b < 0: no point at all
        return None
    g, b, n2 = g[~zero], b[~zero], n2[~zero]
    proj = u0 - ((g @ u0 - b) / n2)[:, None] * g
    i, j = np.triu_indices(len(b), 1)
    det = g[i, 0] * g[j, 1] - g[i, 1] * g[j, 0]
    ok = np.abs(det) > 1e-12 * np.sqrt(n2[i] * n2[j])
    i, j, det = i[ok], j[ok], det[ok]
    cross = np.column_stack(((b[i] * g[j, 1] - b[j] * g[i, 1]) / det, (g[i, 0] * b[j] - g[j, 0] * b[i]) / det))
    cand = np.vstack((proj, cross))
    scale = 1.0 + np.abs(b)[None, :] + np.sqrt(n2)[None, :] * np.abs(cand).max(axis=1, keepdims=True)
    feasible = (cand @ g.T - b[None, :] <= tol * scale).all(axis=1)
    if not feasible.any():
        return None
    cand = cand[feasible]
    return cand[np.argmin(((cand - u0) ** 2).sum(axis=1))]
