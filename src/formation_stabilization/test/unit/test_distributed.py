"""The distributed form of equation (1): one agent's relative update is a row of the vectorised
``update``; asynchronous runs (jittered rates, bounded delays) reach the central fixed point;
the formation_agent's configuration and state (formation_stabilization.distributed)."""
import math

import numpy as np
import pytest
import scipy.sparse as sp
from hypothesis import HealthCheck, given, settings, strategies as st

from formation_stabilization import algorithm as alg, asynchronous, config, distributed

THIRD = 1.0 / 3.0
A4 = np.full((4, 4), THIRD) - THIRD * np.eye(4)
SQUARE = np.array([[0, 0], [0, 3], [3, 3], [3, 0]], float)
LINE = np.array([[0, 0], [1, 1], [2, 2], [3, 3]], float)
SETTINGS = settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])


@st.composite
def problems(draw, max_n=25):
    """(P, A, Z*, h, R) on a random weighted digraph (anchors and isolated nodes included)."""
    rng = np.random.default_rng(draw(st.integers(0, 2 ** 32 - 1)))
    n = draw(st.integers(1, max_n))
    a = rng.uniform(0.05, 3.0, (n, n)) * (rng.random((n, n)) < draw(st.floats(0.0, 1.0)))
    np.fill_diagonal(a, 0.0)
    dim = draw(st.sampled_from([1, 2, 3]))
    p = rng.uniform(-20, 20, (n, dim))
    z = rng.uniform(-5, 5, (n, dim))
    h = draw(st.floats(0.01, 0.99))
    r = alg.rotation_2d(draw(st.floats(-math.pi, math.pi))) if dim == 2 else None
    return p, a, z, h, r


@SETTINGS
@given(problems(), st.booleans())
def test_agent_update_is_a_row_of_update(problem, sparse):
    """update(P, A, b, h, R)[i] == agent_update(p_i, {j: p_j - p_i}, {j: a_ij}, b_i, h, R) for
    every i, with b_i from the agent's own slots (agent_b) equal to row i of b_matrix."""
    p, a, z, h, r = problem
    a_in = sp.csr_matrix(a) if sparse else a
    b = alg.b_matrix(a_in, z)
    central = alg.update(p, a_in, b, h, r)
    scale = 1.0 + np.abs(p).max() + np.abs(z).max()
    for i in range(len(p)):
        w = alg.neighbour_weights(a_in, i)
        assert set(w) == set(np.flatnonzero(a[i] > 0))
        b_i = alg.agent_b(z[i], {j: z[j] for j in w}, w)
        assert np.allclose(b_i, b[i], rtol=0, atol=1e-12 * scale * (1 + sum(w.values())))
        got = alg.agent_update(p[i], {j: p[j] - p[i] for j in w}, w, b_i, h, r)
        assert np.allclose(got, central[i], rtol=0, atol=1e-11 * scale * (1 + sum(w.values())))


def test_agent_step_uses_only_relative_positions():
    """Every position translated (by 0, a few metres, a kilometre): each agent's displacement
    is the same (a relative sensor sees the same) and is equation (1)'s, computed here directly
    from the module's matrix form P' = (1 - h) P + h D_out^-1 (A P + (L Z*) R^T) with numpy, on a
    weighted directed graph with a rotation; its goal moves with the team; an agent with no
    neighbours stays where it is."""
    a = np.array([[0.0, 0.5, 2.0, 0.0], [1.0, 0.0, 0.0, 0.3], [0.0, 0.7, 0.0, 1.2], [0.4, 0.0, 0.9, 0.0]])
    h, r = 0.25, alg.rotation_2d(0.7)
    d = a.sum(axis=1)
    b = (np.diag(d) - a) @ SQUARE                      # L Z*, equation (2)
    p = np.array([[1.0, 2.0], [4.0, 1.0], [3.0, 3.0], [0.5, 5.0]])
    want = (1 - h) * p + h * (a @ p + b @ r.T) / d[:, None] - p
    assert np.abs(want).min() > 0.05                   # every agent moves, in x and y
    for shift in ([0.0, 0.0], [10.0, -3.0], [-250.5, 1000.0]):
        q = p + shift
        moved = (1 - h) * q + h * (a @ q + b @ r.T) / d[:, None] - q
        assert np.allclose(moved, want, rtol=0, atol=1e-9)
        for i in range(4):
            w = {int(j): a[i, j] for j in np.flatnonzero(a[i])}
            rel = {j: q[j] - q[i] for j in w}
            assert np.allclose(alg.agent_step(rel, w, b[i], h, r), want[i], rtol=0, atol=1e-9), (shift, i)
            assert np.allclose(alg.agent_update(q[i], rel, w, b[i], h, r), q[i] + want[i], rtol=0, atol=1e-9)
    assert np.array_equal(alg.agent_step({}, {}, [1.0, 2.0], 0.25, r), [0.0, 0.0])
    assert np.array_equal(alg.agent_update(p[0], {}, {}, [0.0, 0.0], 0.25), p[0])


def test_agent_update_is_not_the_absolute_form_with_a_wrong_sign():
    """A check that can fail: the relative form with p_i - p_j instead of p_j - p_i differs."""
    w = {1: THIRD, 2: THIRD, 3: THIRD}
    p = np.array([[1.0, 2.0], [4.0, 1.0], [3.0, 3.0], [0.5, 5.0]])
    b = alg.b_matrix(A4, SQUARE)
    right = alg.agent_update(p[0], {j: p[j] - p[0] for j in w}, w, b[0], 0.25)
    wrong = alg.agent_update(p[0], {j: p[0] - p[j] for j in w}, w, b[0], 0.25)
    assert np.allclose(right, alg.update(p, A4, b, 0.25)[0])
    assert not np.allclose(wrong, right)


@pytest.mark.parametrize('theta', [0.0, 1.0])
@pytest.mark.parametrize('seed', range(3))
def test_synchronous_agents_are_the_central_iteration(seed, theta):
    """All agents at once, no delay, no jitter: step for step the central iteration, so the
    distributed fixed point is the central one (same start, same end, to 1e-9)."""
    r = alg.rotation_2d(theta)
    p0 = np.random.default_rng(seed).uniform(0, 11, (4, 2))
    central, steps = alg.iterate(p0, A4, SQUARE, 0.25, r, tol=1e-6)
    dist, t, updates = asynchronous.run(p0, A4, SQUARE, 0.25, r, rate=10.0, phases=False, tol=1e-6)
    assert steps is not None and t is not None
    assert updates == 4 * steps
    assert t == pytest.approx((steps - 1) * 0.1)
    assert np.allclose(dist, central, atol=1e-9)


def _eight():
    """formation_bringup/config/eight.yaml's graph: 8 agents, a sparse directed graph."""
    import os
    import yaml
    here = os.path.dirname(os.path.abspath(__file__))
    with open(os.path.join(here, '..', '..', '..', 'formation_bringup', 'config', 'eight.yaml')) as f:
        cfg = config.from_params(yaml.safe_load(f), dim=2)
    return cfg.adjacency, next(iter(cfg.formations.values()))


@pytest.mark.parametrize('graph', ['report', 'eight'])
@pytest.mark.parametrize('seed', range(20))
def test_jittered_delayed_agents_converge(seed, graph):
    """The paper's partially asynchronous result: rates jittered by +-50 %, every neighbour
    position up to 0.3 s (3 periods) old; each of 20 seeds reaches the formation, and its end
    is a fixed point of the central update (the central node would not move it)."""
    a, z = (A4, SQUARE) if graph == 'report' else _eight()
    r = alg.rotation_2d(0.4)
    p0 = np.random.default_rng(100 + seed).uniform(0, 11, (len(z), 2))
    p, t, updates = asynchronous.run(p0, a, z, 0.25, r, rate=10.0, jitter=0.5, max_delay=0.3,
                                     seed=seed, tol=1e-6, t_max=600.0)
    assert t is not None, 'seed %d: shape error %.3g after %d updates' % (seed, alg.shape_error(p, z, r), updates)
    assert alg.shape_error(p, z, r) < 1e-6
    central_step = alg.update(p, a, alg.b_matrix(a, z), 0.25, r)
    assert np.abs(central_step - p).max() < 1e-5


def test_unbounded_delays_break_convergence():
    """The bound on delays matters (and the model applies them): with neighbours seen only as
    they were at the start (every delay longer than the run), no seed reaches the formation."""
    for seed in range(3):
        p0 = np.random.default_rng(seed).uniform(0, 11, (4, 2))
        _, t, _ = asynchronous.run(p0, A4, LINE, 0.25, rate=10.0, jitter=0.5, max_delay=1e6, seed=seed,
                                   t_max=60.0)
        assert t is None


def test_unbounded_h_diverges_so_the_model_can_fail():
    """h = 1.9 (outside (0, 1)) on the report's graph does not converge: the model can say no."""
    p0 = np.random.default_rng(1).uniform(0, 11, (4, 2))
    _, t, _ = asynchronous.run(p0, A4, SQUARE, 1.9, rate=10.0, jitter=0.5, max_delay=0.3, seed=0, t_max=30.0)
    assert t is None


# --- the formation_agent's configuration ---------------------------------------------------
def _report_cfg():
    return config.from_params({'agents': ['turtle0', 'turtle1', 'turtle2', 'turtle3'], 'adjacency': A4.tolist(),
                               'formations': {'square': SQUARE.tolist(), 'line': LINE.tolist()},
                               'formation': 'square'}, dim=2)


def test_agent_params_are_the_agents_row_only():
    rows = distributed.agent_params(_report_cfg())
    assert sorted(rows) == ['turtle0', 'turtle1', 'turtle2', 'turtle3']
    assert rows['turtle2']['neighbours'] == {'turtle0': THIRD, 'turtle1': THIRD, 'turtle3': THIRD}
    assert rows['turtle2']['h'] == 0.25 and rows['turtle2']['rate'] == 10.0
    assert 'adjacency' not in rows['turtle2'] and 'formations' not in rows['turtle2']


def test_agent_params_of_a_sparse_directed_graph():
    a, _ = _eight()
    import os
    import yaml
    here = os.path.dirname(os.path.abspath(__file__))
    with open(os.path.join(here, '..', '..', '..', 'formation_bringup', 'config', 'eight.yaml')) as f:
        cfg = config.from_params(yaml.safe_load(f), dim=2)
    rows = distributed.agent_params(cfg)
    for i, name in enumerate(cfg.agents):
        want = {cfg.agents[j] for j in np.flatnonzero(np.asarray(a)[i] > 0)}
        assert set(rows[name]['neighbours']) == want


@pytest.mark.parametrize('params, param', [
    ({}, 'neighbours'),
    ({'neighbours': [1, 2]}, 'neighbours'),
    ({'neighbours': {'turtle1': 0.0}}, 'neighbours/turtle1'),
    ({'neighbours': {'turtle1': -1}}, 'neighbours/turtle1'),
    ({'neighbours': {'turtle1': float('nan')}}, 'neighbours/turtle1'),
    ({'neighbours': {'turtle1': 'x'}}, 'neighbours/turtle1'),
    ({'neighbours': {'turtle0': 1.0}}, 'neighbours'),
    ({'neighbours': {'1bad': 1.0}}, 'neighbours'),
    ({'neighbours': {}, 'h': 1.0}, 'h'),
    ({'neighbours': {}, 'rate': 0}, 'rate'),
    ({'neighbours': {}, 'jitter': 1.0}, 'jitter'),
    ({'neighbours': {}, 'jitter': -0.1}, 'jitter'),
    ({'neighbours': {}, 'stale_timeout': 0}, 'stale_timeout'),
    ({'neighbours': {}, 'workspace': [0, 0, 1]}, 'workspace'),
    ({'neighbours': {}, 'frame_id': ''}, 'frame_id'),
    ({'neighbours': {}, 'seed': -1}, 'seed'),
])
def test_bad_agent_params_name_the_parameter(params, param):
    with pytest.raises(config.ConfigError) as e:
        distributed.agent_config('turtle0', params)
    assert e.value.param == param


def test_good_agent_params():
    c = distributed.agent_config('turtle0', {'neighbours': {'turtle1': 1, 'turtle2': 0.5}, 'jitter': 0.3,
                                             'workspace': [0, 0, 11, 11]})
    assert c.neighbours == {'turtle1': 1.0, 'turtle2': 0.5}
    assert c.jitter == 0.3 and c.workspace == (0.0, 0.0, 11.0, 11.0) and c.rate == 10.0


# --- the agent's state -------------------------------------------------------------------------
NAMES = ['turtle0', 'turtle1', 'turtle2', 'turtle3']


def _agent(name='turtle0', **kw):
    row = distributed.agent_params(_report_cfg())[name]
    row.update(kw)
    return distributed.Agent(distributed.agent_config(name, row))


def test_agent_goal_is_the_central_goal():
    ag = _agent('turtle2')
    p = np.array([[1.0, 2.0], [4.0, 1.0], [3.0, 3.0], [0.5, 5.0]])
    assert ag.follow('line', 0.5, NAMES, LINE.reshape(-1).tolist(), 1) is None
    assert ag.goal(0.0) == (None, None)
    assert sorted(ag.waiting()) == NAMES
    for k, name in enumerate(NAMES):
        ag.pose(name, p[k, 0], p[k, 1], 1.0)
    g, clamped = ag.goal(1.5)
    central = alg.update(p, A4, alg.b_matrix(A4, LINE), 0.25, alg.rotation_2d(0.5))
    assert np.allclose(g, central[2], atol=1e-12) and not clamped


def test_agent_stops_for_a_silent_neighbour_and_resumes():
    ag = _agent('turtle0', stale_timeout=2.0)
    ag.follow('square', 0.0, NAMES, SQUARE.reshape(-1).tolist(), 0)
    for name in NAMES:
        ag.pose(name, 5.0, 5.0, 0.0)
    for name in ['turtle0', 'turtle2', 'turtle3']:
        ag.pose(name, 5.0, 5.0, 2.5)
    assert ag.goal(1.9)[0] is not None                  # turtle1 last heard at 0 s: not yet silent
    assert ag.goal(2.5) == (None, None)
    assert [s[0] for s in ag.silent(2.5)] == ['turtle1']
    ag.pose('turtle1', 6.0, 5.0, 2.6)
    assert ag.silent(2.6) == [] and ag.goal(2.6)[0] is not None


def test_a_pose_that_only_lags_a_free_running_clock_is_not_silence():
    """Silent means stale in ROS time and nothing come for as long in wall time (the turtle1
    stall: the simulator running free at start-up, a pose 25 ms late was 2 s old)."""
    from formation_stabilization.monitor import Monitor
    ag = _agent('turtle0', stale_timeout=2.0)
    ag.follow('square', 0.0, NAMES, SQUARE.reshape(-1).tolist(), 0)
    m = Monitor(NAMES, tolerance=0.1, stale_timeout=2.0)
    m.select(SQUARE, 0.0, counted=False)
    for k, name in enumerate(NAMES):
        ag.pose(name, 5.0 + k, 5.0, 0.0, wall=100.0)     # ROS time 0 s, come at wall 100 s
        m.pose(k, 5.0 + k, 5.0, 0.0, wall=100.0)
    # ROS time ran 3 s ahead (a free-running simulator) in 0.03 s of wall time: not silent
    assert ag.silent(3.0, 100.03) == [] and ag.goal(3.0, 100.03)[0] is not None
    assert m.silent(3.0, 100.03) == [] and m.step(3.0, 100.03) == ['started']
    # 2.5 s of wall time with nothing: silent, named, no goal
    assert [s[0] for s in ag.silent(3.0, 102.5)] == NAMES and ag.goal(3.0, 102.5) == (None, None)
    assert m.silent(3.0, 102.5) == NAMES
    # wall time alone (ROS time stopped: a paused simulator) is not silence either
    assert ag.silent(1.0, 200.0) == [] and m.silent(1.0, 200.0) == []
    ag.set_paused(True)
    assert ag.goal(3.0, 100.03)[0] is not None and ag.goal(3.0, 102.5) == (None, None)


def test_a_paused_agent_holds_where_it_was_and_resumes_equation_1():
    """set_paused(True): the goal is the robot's position when the pause came, whatever it and
    its neighbours do next, a silent neighbour included; only its own pose going stale stops
    the goal. set_paused(False): equation (1) again, from where the robots are then."""
    ag = _agent('turtle0', stale_timeout=2.0)
    ag.follow('square', 0.0, NAMES, SQUARE.reshape(-1).tolist(), 0)
    p = np.array([[1.0, 2.0], [4.0, 1.0], [3.0, 3.0], [0.5, 5.0]])
    for k, name in enumerate(NAMES):
        ag.pose(name, p[k, 0], p[k, 1], 1.0)
    moving = ag.goal(1.0)[0]
    assert not np.allclose(moving, p[0])
    ag.set_paused(True)
    ag.pose('turtle0', 1.04, 2.03, 1.1)        # it coasts a little past the pause
    ag.pose('turtle2', 9.0, 9.0, 1.1)
    assert np.allclose(ag.goal(1.1)[0], p[0]) and ag.goal(1.1)[1] is False
    ag.set_paused(True)                         # a second request does not move the hold
    assert np.allclose(ag.goal(2.5)[0], p[0])   # turtle1 and turtle3 silent: still held
    assert ag.goal(3.2) == (None, None)         # its own pose 2.1 s old: no goal
    ag.pose('turtle0', 1.04, 2.03, 3.3)
    assert np.allclose(ag.goal(3.3)[0], p[0])
    ag.set_paused(False)
    for k, name in enumerate(NAMES):
        ag.pose(name, p[k, 0] + 0.5, p[k, 1], 4.0)
    central = alg.update(p + [0.5, 0.0], A4, alg.b_matrix(A4, SQUARE), 0.25, alg.rotation_2d(0.0))
    assert np.allclose(ag.goal(4.0)[0], central[0], atol=1e-12)


def test_an_agent_paused_before_its_pose_is_held_where_it_is_first_seen():
    ag = _agent('turtle1')
    ag.set_paused(True)
    assert ag.goal(0.0) == (None, None)
    ag.pose('turtle1', 3.0, 4.0, 0.1)
    ag.pose('turtle1', 3.5, 4.0, 0.2)
    assert np.allclose(ag.goal(0.2)[0], [3.5, 4.0])   # no formation known yet: held all the same
    ag.pose('turtle1', 3.6, 4.0, 0.3)
    assert np.allclose(ag.goal(0.3)[0], [3.5, 4.0])
    ag.forget()                                        # ROS time went back: held where next seen
    ag.pose('turtle1', 1.0, 1.0, 0.0)
    assert np.allclose(ag.goal(0.0)[0], [1.0, 1.0])


def test_agent_ignores_agents_that_are_not_neighbours():
    """A graph where turtle0 senses only turtle1: turtle2's pose makes no difference to its goal."""
    ag = distributed.Agent(distributed.agent_config('turtle0', {'neighbours': {'turtle1': 1.0}}))
    assert ag.sensed == ['turtle0', 'turtle1']
    assert ag.follow('square', 0.0, NAMES, SQUARE.reshape(-1).tolist(), 0) is None
    ag.pose('turtle0', 1.0, 1.0, 0.0)
    ag.pose('turtle1', 2.0, 4.0, 0.0)
    g, _ = ag.goal(0.1)
    # p0 + h (p1 - p0 + (z0 - z1)) with a_01 = 1
    assert np.allclose(g, [1.0, 1.0] + 0.25 * (np.array([1.0, 3.0]) + (SQUARE[0] - SQUARE[1])))


def test_agent_refuses_a_formation_without_its_slots():
    ag = _agent('turtle0')
    assert 'turtle3' in ag.follow('square', 0.0, NAMES[:3], SQUARE[:3].reshape(-1).tolist(), 0)
    assert ag.follow('square', 0.0, NAMES, [0.0] * 7, 0) is not None
    assert ag.follow('square', float('nan'), NAMES, SQUARE.reshape(-1).tolist(), 0) is not None
    assert ag.b is None
    # the order of the message's agents does not matter
    perm = [3, 1, 0, 2]
    assert ag.follow('square', 0.0, [NAMES[k] for k in perm], SQUARE[perm].reshape(-1).tolist(), 0) is None
    assert np.allclose(ag.b, alg.b_matrix(A4, SQUARE)[0])


def test_agent_goal_clamped_into_the_workspace():
    ag = _agent('turtle0', workspace=[0.0, 0.0, 11.0, 11.0])
    ag.follow('far', 0.0, NAMES, (np.array([[-30, 0], [0, 0], [0, 0], [0, 0]], float)).reshape(-1).tolist(), 0)
    for name in NAMES:
        ag.pose(name, 1.0, 1.0, 0.0)
    g, clamped = ag.goal(0.0)
    assert clamped and g[0] == config.WALL_MARGIN      # the margin inside the wall


def test_next_period_jitter_bounds():
    ag = _agent('turtle0', jitter=0.5)
    rng = np.random.default_rng(0)
    periods = [ag.next_period(rng) for _ in range(2000)]
    assert 0.05 <= min(periods) < 0.06 and 0.14 < max(periods) <= 0.15
    assert _agent('turtle0').next_period(rng) == 0.1


# --- the coordinator's monitor -------------------------------------------------------------------
def test_monitor_started_reached_left_and_silent():
    from formation_stabilization.monitor import HOLD, Monitor
    m = Monitor(NAMES, tolerance=0.1, stale_timeout=2.0)
    m.select(SQUARE, 0.0, counted=False)
    assert m.step(0.0) == [] and math.isnan(m.error) and m.waiting() == NAMES
    for k, name in enumerate(NAMES):
        m.pose(k, *(SQUARE[k] + [4.0, 4.0]), 0.0)        # the square, translated: error 0
    assert m.step(0.1) == ['started'] and m.error < 1e-12
    assert m.step(0.1 + HOLD - 0.01) == []
    assert m.step(0.1 + HOLD) == ['reached'] and m.reached_at == 0.1
    m.pose(0, 9.0, 9.0, 1.2)
    assert m.step(1.2) == ['left'] and not m.reached
    m.pose(0, 4.0, 4.0, 1.3)
    assert m.step(2.5) == [] and m.silent(2.5) == ['turtle1', 'turtle2', 'turtle3']
    assert m.step(2.5 + HOLD + 1) == [] and not m.reached        # silent agents: never reached
    m.select(LINE, 0.5)
    assert m.change == 1 and m.started is None and not m.reached
