"""Unit tests of the ROS-free formation algorithm (equations 1 and 2) and its diagnostics."""
import math

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st, HealthCheck

from formation_stabilization import algorithm as alg

THIRD = 1.0 / 3.0
A4 = np.full((4, 4), THIRD) - THIRD * np.eye(4)
SQUARE = np.array([[0, 0], [0, 3], [3, 3], [3, 0]], float)
LINE = np.array([[0, 0], [1, 1], [2, 2], [3, 3]], float)


def report_update(ps, a, z, theta, h):
    """The report's own loop (section 4.2), with R applied counter-clockwise as in equation 1."""
    n, dim = z.shape
    d = np.diag(a.sum(axis=1))
    kron = np.kron(np.identity(dim), d - a)
    b = (kron @ z.reshape(n * dim, order='F')).reshape(n, dim, order='F')
    rb = b @ alg.rotation_2d(theta).T
    out = []
    for i in range(n):
        out.append((1.0 - h) * ps[i] + (h / d[i][i]) * (a[i] @ ps + rb[i]))
    return np.array(out)


def test_b_is_kronecker_form():
    rng = np.random.default_rng(1)
    a = rng.uniform(0, 1, (5, 5)) * (1 - np.eye(5))
    z = rng.normal(size=(5, 3))
    kron = np.kron(alg.laplacian(a), np.eye(3))  # (L (x) I_d) acting on the agent-major stacking
    assert np.allclose(alg.b_matrix(a, z).reshape(-1), kron @ z.reshape(-1))


@pytest.mark.parametrize('theta', [0.0, 0.7, -2.0])
def test_update_matches_report_loop(theta):
    rng = np.random.default_rng(2)
    p = rng.uniform(0, 11, (4, 2))
    got = alg.update(p, A4, alg.b_matrix(A4, LINE), 0.25, alg.rotation_2d(theta))
    assert np.allclose(got, report_update(p, A4, LINE, theta, 0.25), atol=1e-12)


def test_rotation_is_counter_clockwise():
    assert np.allclose(alg.rotation_2d(math.pi / 2) @ [1, 0], [0, 1])


@pytest.mark.parametrize('z', [SQUARE, LINE], ids=['square', 'line'])
@pytest.mark.parametrize('seed', range(5))
def test_report_shapes_reached_from_random_starts(z, seed):
    p0 = np.random.default_rng(seed).uniform(0, 11.09, (4, 2))
    p, steps = alg.iterate(p0, A4, z, 0.25, tol=1e-6)
    assert steps is not None and steps <= 45
    assert alg.shape_error(p, z) < 1e-6


@pytest.mark.parametrize('theta', [0.0, math.pi / 2, 2.5])
def test_fixed_point_is_rotated_shape_plus_translation(theta):
    r = alg.rotation_2d(theta)
    p, _ = alg.iterate(np.random.default_rng(3).uniform(0, 11, (4, 2)), A4, SQUARE, 0.25, r, tol=1e-13)
    offset = p - SQUARE @ r.T
    assert np.allclose(offset, offset[0], atol=1e-11)        # one translation for every agent
    fixed = SQUARE @ r.T + np.array([4.0, -1.5])
    assert np.allclose(alg.update(fixed, A4, alg.b_matrix(A4, SQUARE), 0.25, r), fixed, atol=1e-12)


def test_shape_error_shrinks_by_two_thirds_per_step():
    p = np.random.default_rng(4).uniform(0, 11, (4, 2))
    b = alg.b_matrix(A4, SQUARE)
    errors = []
    for _ in range(20):
        errors.append(alg.shape_error(p, SQUARE))
        p = alg.update(p, A4, b, 0.25)
    ratios = np.array(errors[1:]) / np.array(errors[:-1])
    assert np.allclose(ratios, 2.0 / 3.0, atol=1e-9)


def test_report_graph_diagnostics():
    assert alg.contraction(A4, 0.25) == pytest.approx(2.0 / 3.0, abs=1e-12)
    h, rho, at_limit, _ = alg.optimal_h(A4)
    assert h == pytest.approx(0.75, abs=1e-6) and rho == pytest.approx(0.0, abs=1e-6) and not at_limit
    p, steps = alg.iterate(np.random.default_rng(5).uniform(0, 11, (4, 2)), A4, SQUARE, 0.75)
    assert steps == 1


def _ring(n, directed):
    a = np.zeros((n, n))
    for i in range(n):
        a[i, (i + 1) % n] = 1
        if not directed:
            a[i, (i - 1) % n] = 1
    return a


def _path(n):
    a = np.zeros((n, n))
    for i in range(n - 1):
        a[i, i + 1] = a[i + 1, i] = 1
    return a


@pytest.mark.parametrize('a, rho025, h_best, rho_best', [
    (_ring(4, False), 0.75, 2 / 3, 1 / 3),
    (_path(4), 0.875, 0.8, 0.6),
    (_ring(4, True), 0.791, 0.5, 0.707),
], ids=['undirected ring', 'path', 'directed ring'])
def test_contraction_table_of_the_reference(a, rho025, h_best, rho_best):
    assert alg.contraction(a, 0.25) == pytest.approx(rho025, abs=1e-3)
    h, rho, at_limit, _ = alg.optimal_h(a)
    assert h == pytest.approx(h_best, abs=1e-3) and rho == pytest.approx(rho_best, abs=1e-3) and not at_limit


def test_anchor_holds_and_others_form_around_it():
    a = np.zeros((4, 4))
    a[1, 0] = a[2, 1] = a[3, 2] = a[1, 2] = 1.0    # agent 0 senses nobody: the anchor
    assert alg.globally_reachable_nodes(a) == [0]
    p0 = np.random.default_rng(6).uniform(0, 11, (4, 2))
    p, steps = alg.iterate(p0, a, SQUARE, 0.25)
    assert steps is not None
    assert np.allclose(p[0], p0[0])
    assert np.allclose(p - p[0], SQUARE - SQUARE[0], atol=1e-5)


def test_globally_reachable_nodes():
    assert alg.globally_reachable_nodes(A4) == [0, 1, 2, 3]
    assert alg.globally_reachable_nodes(_ring(5, True)) == [0, 1, 2, 3, 4]
    two_sinks = np.zeros((3, 3))
    two_sinks[0, 1] = two_sinks[0, 2] = 1
    assert alg.globally_reachable_nodes(two_sinks) == []
    chain = np.zeros((3, 3))
    chain[0, 1] = chain[1, 2] = 1
    assert alg.globally_reachable_nodes(chain) == [2]


# --- property-based: any weighted digraph with a globally reachable node converges -------------

@st.composite
def rooted_digraphs(draw, min_n=2, max_n=8):
    """A weighted digraph in which node `root` is globally reachable: a random spanning in-tree
    towards the root, plus random extra edges."""
    n = draw(st.integers(min_n, max_n))
    order = draw(st.permutations(range(n)))
    a = np.zeros((n, n))
    weight = st.floats(0.1, 3.0)
    for k in range(1, n):                  # each later node points at an earlier one: reaches the root
        a[order[k], order[draw(st.integers(0, k - 1))]] = draw(weight)
    for _ in range(draw(st.integers(0, n * (n - 1) // 2))):
        i, j = draw(st.integers(0, n - 1)), draw(st.integers(0, n - 1))
        if i != j:
            a[i, j] = draw(weight)
    return a, order[0]


def _random_rotation(dim, angle):
    if dim == 2:
        return alg.rotation_2d(angle)
    r = np.eye(dim)
    if dim >= 2:
        r[:2, :2] = alg.rotation_2d(angle)
    return r


@settings(max_examples=80, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(g=rooted_digraphs(), dim=st.integers(1, 3), h=st.floats(0.05, 0.95),
       theta=st.floats(-math.pi, math.pi), seed=st.integers(0, 2 ** 31))
def test_converges_to_rotated_formation_on_any_rooted_digraph(g, dim, h, theta, seed):
    a, root = g
    n = a.shape[0]
    rng = np.random.default_rng(seed)
    z = rng.uniform(-5, 5, (n, dim))
    r = _random_rotation(dim, theta)
    assert root in alg.globally_reachable_nodes(a)
    assert alg.contraction(a, h) < 1.0
    p, steps = alg.iterate(rng.uniform(-20, 20, (n, dim)), a, z, h, r, tol=1e-6, max_steps=200000)
    assert steps is not None, 'no convergence (contraction %.6f)' % alg.contraction(a, h)
    offset = p - z @ r.T
    assert np.allclose(offset, offset.mean(axis=0), atol=1e-5)


@st.composite
def unrooted_digraphs(draw):
    """Two groups with no edge from either to the other: no node is reachable from all."""
    n1, n2 = draw(st.integers(1, 4)), draw(st.integers(1, 4))
    n = n1 + n2
    a = np.zeros((n, n))
    for _ in range(draw(st.integers(0, n * n))):
        i, j = draw(st.integers(0, n - 1)), draw(st.integers(0, n - 1))
        if i != j and (i < n1) == (j < n1):
            a[i, j] = draw(st.floats(0.1, 3.0))
    perm = draw(st.permutations(range(n)))
    return a[np.ix_(perm, perm)]


@given(a=unrooted_digraphs())
def test_no_globally_reachable_node_found_when_there_is_none(a):
    assert alg.globally_reachable_nodes(a) == []


# --- optimal_h when the best h is at the limit h -> 1 ------------------------------------------

def _truncated_icosahedron():
    """Adjacency (60 x 60, unit weights) of the truncated icosahedron's edge graph, the shape of
    the paper's 60-agent simulation. Its vertices are the icosahedron's directed edges (v, w)
    (the point 2/3 of the way from w to v); (v, w) is joined to (w, v) and to the (v, u) whose u
    neighbours w (the pentagon around v)."""
    phi = (1 + 5 ** 0.5) / 2
    ico = []
    for s1 in (-1, 1):
        for s2 in (-1, 1):
            ico += [(0, s1, s2 * phi), (s1, s2 * phi, 0), (s2 * phi, 0, s1)]
    ico = np.array(ico, float)
    near = np.isclose(np.linalg.norm(ico[:, None] - ico[None], axis=2), 2.0)
    darts = [(v, w) for v in range(12) for w in range(12) if near[v, w]]
    index = {d: k for k, d in enumerate(darts)}
    a = np.zeros((len(darts), len(darts)))
    for (v, w), k in index.items():
        a[k, index[(w, v)]] = 1
        for u in np.flatnonzero(near[v] & near[w]):
            a[k, index[(v, u)]] = 1
    points = np.array([(2 * ico[v] + ico[w]) / 3 for v, w in darts])
    return a, points


def test_truncated_icosahedron_graph():
    a, points = _truncated_icosahedron()
    assert a.shape == (60, 60) and (a == a.T).all()
    assert (a.sum(axis=1) == 3).all() and a.sum() / 2 == 90          # 3-regular, 90 edges
    i, j = np.nonzero(np.triu(a))                                     # an Archimedean solid:
    lengths = np.linalg.norm(points[i] - points[j], axis=1)           # every edge alike long
    assert np.allclose(lengths, lengths[0])
    assert alg.globally_reachable_nodes(a) == list(range(60))


def test_optimal_h_at_the_limit_says_so():
    """The contraction of the truncated icosahedron keeps falling as h -> 1."""
    a, _ = _truncated_icosahedron()
    grid = np.linspace(0.5, 0.999999, 200)
    assert (np.diff([alg.contraction(a, h) for h in grid]) < 0).all()
    best = alg.optimal_h(a)
    h, rho = best[0], best[1]
    assert '%.3f' % h != '1.000'                 # what the node logged: an h it does not accept
    assert rho == pytest.approx(alg.contraction(a, h), abs=1e-12)
    assert best.at_limit
    assert 0 < best.h < 1 and best.h == alg.USABLE_H_BELOW_LIMIT    # an h the node accepts
    assert best.rho == pytest.approx(alg.contraction(a, best.h), abs=1e-12)
    # The infimum, lim h->1: 1 - kappa_2 with kappa_2 = 1 - mu_2, mu_2 = 2.7566/3 the second
    # largest eigenvalue of D^-1 A (C60's second adjacency eigenvalue over its degree).
    mu = np.sort(np.linalg.eigvalsh(a / 3))
    assert best.rho_inf == pytest.approx(mu[-2], abs=1e-9) and best.rho_inf == pytest.approx(0.9189, abs=1e-4)
    assert best.rho_inf < best.rho < alg.contraction(a, 0.25)
    text = best.describe()
    assert 'h -> 1' in text and 'not allowed' in text and '%.3f' % best.rho_inf in text
    assert 'h=1.000' not in text and 'h=0.99 gives %.3f' % best.rho in text


def test_optimal_h_inside_the_interval_is_not_at_the_limit():
    best = alg.optimal_h(A4)
    assert not best.at_limit and best.rho_inf == best.rho
    assert best.describe() == 'best h=0.750 gives 0.000'
