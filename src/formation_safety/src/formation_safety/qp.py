"""The quadratic programs of the safety filters: min 1/2 x'Px + q'x s.t. Gx <= h, with cvxopt
(the filters' solver) or scipy's SLSQP (a second opinion, and the cost comparison of
bench/safety.py). ROS-free."""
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
