"""The sparse core gives the dense results: scipy.sparse adjacencies against dense ones."""
import math

import numpy as np
import pytest
import scipy.sparse as sp
from hypothesis import HealthCheck, given, settings, strategies as st

from formation_stabilization import algorithm as alg, config

TOL = 1e-12
FORMATS = {
    'csr_matrix': sp.csr_matrix, 'csc_matrix': sp.csc_matrix, 'coo_matrix': sp.coo_matrix,
    'lil_matrix': sp.lil_matrix, 'csr_array': sp.csr_array, 'coo_array': sp.coo_array,
}
SLOW = settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])


def _random_graph(rng, n, density, anchors=0):
    a = rng.uniform(0.05, 3.0, (n, n)) * (rng.random((n, n)) < density)
    np.fill_diagonal(a, 0.0)
    for i in rng.choice(n, size=min(anchors, n), replace=False):
        a[i] = 0.0                                # an agent that senses nobody
    return a


@st.composite
def graphs(draw, max_n=40):
    """(dense A, the same A in a random scipy.sparse format, rng): any digraph, with anchors, and
    with stored zeros and duplicate entries in COO (which must not change A's meaning)."""
    rng = np.random.default_rng(draw(st.integers(0, 2 ** 32 - 1)))
    n = draw(st.integers(1, max_n))
    a = _random_graph(rng, n, draw(st.floats(0.0, 1.0)), draw(st.integers(0, 2)))
    fmt = draw(st.sampled_from(sorted(FORMATS)))
    if draw(st.booleans()):                       # split each weight in two COO entries, plus zeros
        i, j = np.nonzero(a)
        zi, zj = rng.integers(0, n, 3), rng.integers(0, n, 3)
        rows = np.concatenate([i, i, zi])
        cols = np.concatenate([j, j, zj])
        vals = np.concatenate([a[i, j] * 0.25, a[i, j] * 0.75, np.zeros(3)])
        s = FORMATS[fmt](sp.coo_matrix((vals, (rows, cols)), shape=(n, n)))
    else:
        s = FORMATS[fmt](a)
    return a, s, rng


@SLOW
@given(g=graphs(), dim=st.integers(1, 3), h=st.floats(0.01, 0.99), theta=st.floats(-math.pi, math.pi))
def test_update_and_b_are_the_dense_ones(g, dim, h, theta):
    a, s, rng = g
    n = a.shape[0]
    z = rng.uniform(-5, 5, (n, dim))
    p = rng.uniform(-20, 20, (n, dim))
    r = None if dim != 2 else alg.rotation_2d(theta)
    assert np.abs(alg.out_degrees(s) - alg.out_degrees(a)).max() < TOL
    assert np.abs(alg.laplacian(s).toarray() - alg.laplacian(a)).max() < TOL
    b, bs = alg.b_matrix(a, z), alg.b_matrix(s, z)
    assert bs.shape == b.shape and np.abs(bs - b).max() < TOL
    for _ in range(5):                            # a few steps: the two paths stay together
        new, new_s = alg.update(p, a, b, h, r), alg.update(p, s, bs, h, r)
        assert isinstance(new_s, np.ndarray) and new_s.shape == new.shape
        assert np.abs(new_s - new).max() < TOL
        p = new
    assert alg.edge_count(s) == alg.edge_count(a) == np.count_nonzero(a)


@SLOW
@given(g=graphs())
def test_reachability_is_the_dense_one(g):
    a, s, _ = g
    expected = alg._reachable_by_closure(a)      # the transitive closure, kept as the oracle
    assert alg.globally_reachable_nodes(a) == expected
    assert alg.globally_reachable_nodes(s) == expected


def test_reachability_examples():
    chain = sp.csr_matrix(([1.0, 1.0], ([0, 1], [1, 2])), shape=(3, 3))
    assert alg.globally_reachable_nodes(chain) == [2]
    two_sinks = sp.csr_matrix(([1.0, 1.0], ([0, 0], [1, 2])), shape=(3, 3))
    assert alg.globally_reachable_nodes(two_sinks) == []
    assert alg.globally_reachable_nodes(sp.csr_matrix((1, 1))) == [0]
    stored_zero = sp.csr_matrix(([1.0, 0.0], ([0, 1], [1, 0])), shape=(2, 2))   # 1 -> 0 is no edge
    assert alg.globally_reachable_nodes(stored_zero) == [1]
    assert alg.globally_reachable_nodes(ring(10000)) == list(range(10000))


@settings(max_examples=40, deadline=None)
@given(g=graphs(max_n=12), h=st.floats(0.05, 0.95))
def test_contraction_is_the_dense_one(g, h):
    a, s, _ = g
    assert alg.contraction(s, h) == pytest.approx(alg.contraction(a, h), abs=TOL)


def test_contraction_refuses_a_large_sparse_graph():
    with pytest.raises(ValueError, match='SPECTRUM_MAX_AGENTS'):
        alg.contraction(ring(alg.SPECTRUM_MAX_AGENTS + 1), 0.25)


def ring(n, k=4):
    """Each agent senses its k nearest on a ring (k/2 on each side), weights 1/k, as CSR."""
    offsets = [o for o in range(-(k // 2), k // 2 + 1) if o]
    rows = np.repeat(np.arange(n), len(offsets))
    cols = (rows + np.tile(offsets, n)) % n
    return sp.csr_matrix((np.full(rows.size, 1.0 / k), (rows, cols)), shape=(n, n))


@pytest.mark.parametrize('name, a', [
    ('ring 1000', ring(1000)),
    ('complete 1000', sp.csr_matrix((np.ones((1000, 1000)) - np.eye(1000)) / 999)),
])
def test_large_graphs_match_dense(name, a):
    rng = np.random.default_rng(7)
    dense = a.toarray()
    z = rng.uniform(0, 100, (1000, 2))
    p = rng.uniform(0, 100, (1000, 2))
    r = alg.rotation_2d(1.1)
    assert np.abs(alg.b_matrix(a, z) - alg.b_matrix(dense, z)).max() < TOL
    b = alg.b_matrix(dense, z)
    assert np.abs(alg.update(p, a, b, 0.25, r) - alg.update(p, dense, b, 0.25, r)).max() < TOL


def test_ring_converges_to_the_formation():
    n = 200
    a = ring(n)
    z = np.c_[np.cos(np.arange(n) * 2 * np.pi / n), np.sin(np.arange(n) * 2 * np.pi / n)] * 30
    p, steps = alg.iterate(np.random.default_rng(8).uniform(-50, 50, (n, 2)), a, z, 0.5, tol=1e-3,
                           max_steps=200000)
    assert steps is not None and alg.shape_error(p, z) < 1e-3


def test_the_rule_picks_sparse_for_large_sparse_graphs_only():
    assert alg.use_sparse(10000, 40000) and alg.use_sparse(alg.SPARSE_MIN_AGENTS, 4 * alg.SPARSE_MIN_AGENTS)
    assert not alg.use_sparse(alg.SPARSE_MIN_AGENTS - 1, 0)                      # small: dense
    n = 1000
    assert not alg.use_sparse(n, n * (n - 1))                                    # complete: dense
    assert alg.is_sparse(alg.preferred(ring(1000).toarray()))
    assert not alg.is_sparse(alg.preferred(ring(10)))
    complete = (np.ones((n, n)) - np.eye(n)) / (n - 1)
    kept = alg.preferred(sp.csr_matrix(complete))
    assert isinstance(kept, np.ndarray) and np.array_equal(kept, complete)
    assert np.array_equal(alg.preferred(ring(1000).toarray()).toarray(), ring(1000).toarray())


# --- the config ------------------------------------------------------------------------------

def _params(n, adjacency):
    return {'agents': ['a%d' % i for i in range(n)], 'adjacency': adjacency,
            'formations': {'f': np.arange(2.0 * n).reshape(n, 2).tolist()}, 'formation': 'f'}


@SLOW
@given(g=graphs())
def test_config_takes_a_sparse_adjacency_as_it_takes_a_dense_one(g):
    a, s, _ = g
    n = a.shape[0]
    before = s.copy()
    try:
        dense = config.from_params(_params(n, a.tolist()))
    except config.ConfigError as e:
        with pytest.raises(config.ConfigError) as got:
            config.from_params(_params(n, s))
        assert str(got.value) == str(e)
        return
    cfg = config.from_params(_params(n, s))
    assert alg.is_sparse(cfg.adjacency) and cfg.adjacency.format == 'csr'
    assert np.abs(cfg.adjacency.toarray() - dense.adjacency).max() < TOL
    assert cfg.anchors == dense.anchors
    assert cfg.adjacency.nnz == np.count_nonzero(a)          # stored zeros are dropped
    assert (s != before).nnz == 0                              # the caller's matrix is untouched


BAD = [('nan', math.nan, 'not finite'), ('inf', math.inf, 'not finite'), ('-inf', -math.inf, 'not finite'),
       ('negative', -0.5, 'must be >= 0'), ('self-loop', 0.5, 'diagonal must be 0')]


@settings(max_examples=100, deadline=None)
@given(seed=st.integers(0, 2 ** 32 - 1), n=st.integers(2, 12), bad=st.sampled_from(BAD),
       count=st.integers(1, 3), fmt=st.sampled_from(sorted(FORMATS)))
def test_bad_weights_get_the_dense_refusal_word_for_word(seed, n, bad, count, fmt):
    rng = np.random.default_rng(seed)
    a = (np.ones((n, n)) - np.eye(n)) / (n - 1)
    for _ in range(count):
        i, j = rng.integers(0, n, 2)
        if bad[0] == 'self-loop':
            j = i
        elif i == j:
            j = (i + 1) % n
        a[i, j] = bad[1]
    with pytest.raises(config.ConfigError) as dense:
        config.adjacency(a.tolist(), n)
    with pytest.raises(config.ConfigError) as sparse:
        config.adjacency(FORMATS[fmt](a), n)
    assert bad[2] in str(dense.value)
    assert str(sparse.value) == str(dense.value) and sparse.value.param == 'adjacency'


@pytest.mark.parametrize('shape, match', [((3, 4), 'has 3 rows, expected 4'),
                                          ((4, 3), 'has 3 columns, expected 4')])
def test_sparse_of_the_wrong_shape_is_refused(shape, match):
    with pytest.raises(config.ConfigError, match=match):
        config.adjacency(sp.csr_matrix(shape), 4)


def test_sparse_without_a_globally_reachable_node_is_refused():
    two = sp.csr_matrix(([1.0, 1.0], ([0, 2], [1, 3])), shape=(4, 4))
    with pytest.raises(config.ConfigError, match='globally reachable'):
        config.adjacency(two, 4)


def test_sparse_booleans_are_refused():
    with pytest.raises(config.ConfigError, match='real numbers'):
        config.adjacency(sp.csr_matrix(np.ones((3, 3), bool) ^ np.eye(3, dtype=bool)), 3)


def test_unsorted_duplicate_csr_is_read_as_its_matrix():
    # Row 0 stores column 3, then column 1 twice: A[0][1] = -2 + 0.5, and it comes first row-major.
    raw = sp.csr_matrix((np.array([-1.0, -2.0, 0.5, 1, 1, 1]), np.array([3, 1, 1, 0, 0, 0]),
                         np.array([0, 3, 4, 5, 6])), shape=(4, 4))
    with pytest.raises(config.ConfigError) as dense:
        config.adjacency(raw.toarray().tolist(), 4)
    with pytest.raises(config.ConfigError) as sparse:
        config.adjacency(raw, 4)
    assert 'entry [0][1] is -1.5' in str(dense.value) and str(sparse.value) == str(dense.value)
