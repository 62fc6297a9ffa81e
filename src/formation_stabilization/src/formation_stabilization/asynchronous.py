"""Partially asynchronous runs of equation (1), ROS-free: every agent updates at its own jittered
pace from delayed copies of its neighbours' positions, as the formation_agent nodes do.

Agent i updates at times t_i(k+1) = t_i(k) + (1 / rate) (1 + U(-jitter, jitter)), from a random
phase; at each update it takes every neighbour's position as it was up to ``max_delay`` seconds
earlier (uniform, drawn per neighbour and update: message latency), its own current one, and
moves to ``algorithm.agent_update``. Delays are bounded and every agent updates at least once in
every (1 + jitter) / rate seconds: Cortés' partially asynchronous setting, in which the
iteration still converges to the formation (Automatica 45(12), 2009, section 5).
"""
import bisect
import heapq

import numpy as np

from . import algorithm


def run(p0, a, z, h, r=None, rate=10.0, jitter=0.0, max_delay=0.0, seed=0, tol=1e-6, t_max=600.0,
        phases=True):
    """Simulates the agents from positions ``p0`` until the shape error is below ``tol``.

    Returns (P, t, updates): the final positions, the time (s) the error went below ``tol``
    (None when it did not within ``t_max``) and the number of agent updates. ``phases`` False
    starts every agent at t = 0 (with jitter 0 and max_delay 0 that is the synchronous ``update``).
    """
    rng = np.random.default_rng(seed)
    p = np.array(p0, dtype=float)
    n = len(p)
    a_dense = a.toarray() if algorithm.is_sparse(a) else np.asarray(a, dtype=float)
    b = algorithm.b_matrix(a_dense, z)
    weights = [algorithm.neighbour_weights(a_dense, i) for i in range(n)]
    period = 1.0 / rate
    history = [([0.0], [p[i].copy()]) for i in range(n)]      # per agent: times, positions
    queue = [((rng.uniform(0.0, period) if phases else 0.0), i) for i in range(n)]
    heapq.heapify(queue)
    updates = 0
    if algorithm.shape_error(p, z, r) < tol:
        return p, 0.0, 0
    while queue:
        t, i = heapq.heappop(queue)
        if t > t_max:
            break
        # Every update due at the same instant reads the positions from before any of them
        # (the synchronous case), so collect them first.
        batch = [i]
        while queue and queue[0][0] == t:
            batch.append(heapq.heappop(queue)[1])
        new = {}
        for i in batch:
            relative = {}
            for j in weights[i]:
                times, values = history[j]
                seen = t - (rng.uniform(0.0, max_delay) if max_delay > 0 else 0.0)
                k = bisect.bisect_right(times, seen) - 1
                relative[j] = values[max(k, 0)] - p[i]
            new[i] = algorithm.agent_update(p[i], relative, weights[i], b[i], h, r)
        for i, v in new.items():
            p[i] = v
            history[i][0].append(t)
            history[i][1].append(v.copy())
            updates += 1
            step = period * (1.0 + (rng.uniform(-jitter, jitter) if jitter > 0 else 0.0))
            heapq.heappush(queue, (t + step, i))
        if algorithm.shape_error(p, z, r) < tol:
            return p, t, updates
    return p, None, updates
