#!/usr/bin/env python3
"""Benchmark: one step of equation (1), and b, at n = 4 ... 10,000 agents: the report's own loop
against formation_stabilization.algorithm with a dense and with a sparse (CSR) adjacency.

Run after sourcing devel/setup.bash:
    /usr/bin/python3 bench/algorithm_step.py [--repeats 7] [--json FILE] [--quick]
Graphs: the complete graph (the report's, generalised: a_ij = 1/(n-1)) up to 1,000 agents, and a
ring on which each agent senses its 4 nearest (2 each side, a_ij = 1/4) from 100 agents. Every
implementation is timed in the same loop, one after the other, repeat after repeat, so their
ratios are side by side; each figure is the median over the repeats (3 at 10,000 agents) of the
time per call (calls are batched to about 20 ms per sample). Before timing, every implementation's result is checked
against the sparse one (the largest difference is printed). --quick: fewer sizes and repeats.
"""
import argparse
import json
import os
import socket
import statistics
import sys
import time

import numpy as np
import scipy.sparse as sp

from formation_stabilization import algorithm as alg
from headless_turtlesim.kinematics import WORLD


# --- the report's implementation (its section 4.2), as printed ---------------------------------
# The report's code uses module globals: n, dim, a (A(G), dense), d (D_out(G) as an n x n matrix).
# Only the globals are set up here (report_setup); the three functions are the report's, with
# its comments, and its R (clockwise rows, applied on the right: b R(theta) = b R_ccw(theta)^T).
n = dim = a = d = None


def report_setup(adjacency, dimension):
    global n, dim, a, d
    a = np.asarray(adjacency, dtype=float)
    n, dim = a.shape[0], dimension
    d = np.diag(a.sum(axis=1))


# finds the b Matrix in the JOR formula given
# the formation z
def findB(z):
    # vectorize the z matrix
    z = z.reshape(1, n*dim, order='F')
    # kron = (D_{out}(G) - A(G)) \otimes I_d
    kron = np.kron(np.identity(dim), (d - a))
    # b = (kron)Z^* and convert b matrix back to n x d
    b = (np.inner(kron, z)).reshape(n, dim, order='F')
    return b


# 2D rotation matrix for a given theta
def R(theta):
    return np.array([[np.cos(theta), np.sin(theta)],
                     [-np.sin(theta), np.cos(theta)]])


# Algorithm for Updating the Goal Positions
# ps - nxd matrix representing positions of all agents
# b - b matrix in JOR algorithm
# theta - angle of the matrix
# h - convergence rate [0-1]
#     0 -> never
#     1 -> instantly
def updateGoalPoses(ps, b, theta=0., h=.25):
    # declare an empty matrix of dim columns
    toReturn = np.empty([0, dim])
    # calculate Rb
    rb = np.dot(b, R(theta))
    # loop through position of each agent
    for i in range(n):
        # initialize a vector of zero
        summ = np.zeros(dim)
        # summ = \sum_{j \neq i} a_{ij} p_j(l)
        summ = np.dot(a[i], ps)
        # p_i(l+1) = (1-h)p_i(l) + h\frac{1}{d_i}(summ + Rb_i)
        p_new = (1.0-h)*ps[i] + (h/d[i][i])*(summ + rb[i])
        # stack the positions together to build the updated pos matrix
        toReturn = np.append(toReturn, [p_new], axis=0)
    return toReturn
# --- end of the report's code -----------------------------------------------------------------


def report_loop_preallocated(ps, b, theta=0., h=.25):
    """updateGoalPoses with np.append replaced by a store into a preallocated array: the
    difference is what np.append's copying costs (profile, not the report's code)."""
    out = np.empty([n, dim])
    rb = np.dot(b, R(theta))
    for i in range(n):
        summ = np.dot(a[i], ps)
        out[i] = (1.0-h)*ps[i] + (h/d[i][i])*(summ + rb[i])
    return out


THETA, H = 0.7, 0.25
KRON_MAX = 1000      # findB's kron is (n dim)^2 doubles: 32 MB at 1,000 agents, 3.2 GB at 10,000


def complete(k):
    return sp.csr_matrix((np.ones((k, k)) - np.eye(k)) / (k - 1))


def ring(k, near=4):
    offsets = [o for o in range(-(near // 2), near // 2 + 1) if o]
    rows = np.repeat(np.arange(k), len(offsets))
    cols = (rows + np.tile(offsets, k)) % k
    return sp.csr_matrix((np.full(rows.size, 1.0 / near), (rows, cols)), shape=(k, k))


def timed(calls, repeats, target=0.02):
    """{name: median seconds per call}: each repeat times every call once, in turn (batched to
    about `target` seconds a sample), so slow phases of a shared machine hit all of them."""
    batch = {}
    for name, f in calls.items():
        t0 = time.perf_counter()
        f()
        once = time.perf_counter() - t0
        batch[name] = max(1, int(target / max(once, 1e-7)))
    samples = {name: [] for name in calls}
    for _ in range(repeats):
        for name, f in calls.items():
            k = batch[name]
            t0 = time.perf_counter()
            for _ in range(k):
                f()
            samples[name].append((time.perf_counter() - t0) / k)
    return {name: statistics.median(s) for name, s in samples.items()}


def one_case(graph, k, adjacency, repeats, rng):
    dense = adjacency.toarray()
    z = rng.uniform(-k ** 0.5, k ** 0.5, (k, 2))          # a formation of about 1 m spacing
    p = rng.uniform(0, WORLD, (k, 2))
    r = alg.rotation_2d(THETA)
    report_setup(dense, 2)
    b = alg.b_matrix(adjacency, z)
    want = alg.update(p, adjacency, b, H, r)
    steps = {'report': lambda: updateGoalPoses(p, b, THETA, H),
             'report, preallocated': lambda: report_loop_preallocated(p, b, THETA, H),
             'dense': lambda: alg.update(p, dense, b, H, r),
             'sparse': lambda: alg.update(p, adjacency, b, H, r)}
    bs = {'report': lambda: findB(z), 'dense': lambda: alg.b_matrix(dense, z),
          'sparse': lambda: alg.b_matrix(adjacency, z)}
    if k > KRON_MAX:
        del bs['report']
    diff = max(float(np.abs(f() - want).max()) for f in steps.values())
    diff = max([diff] + [float(np.abs(f() - b).max()) for f in bs.values()])
    if k >= 10000:          # the report's loop takes about a second a call there
        repeats = min(repeats, 3)
    step = timed(steps, repeats)
    bt = timed(bs, max(3, repeats // 2))
    parts = timed({'A P (CSR product)': lambda: adjacency @ p,
                   'out-degrees': lambda: alg.out_degrees(adjacency),
                   'shape_error': lambda: alg.shape_error(p, z, r),
                   'reachability': lambda: alg.globally_reachable_nodes(adjacency)}, max(3, repeats // 2))
    row = {'graph': graph, 'n': k, 'edges': int(adjacency.nnz), 'max_difference': diff,
           'step_s': step, 'b_s': bt, 'sparse_parts_s': parts,
           'report_over_sparse': step['report'] / step['sparse'],
           'dense_over_sparse': step['dense'] / step['sparse'],
           'node_picks': 'sparse' if alg.use_sparse(k, adjacency.nnz) else 'dense'}
    if 'report' not in bt:
        row['b_report_skipped'] = 'np.kron would allocate %.1f GB' % ((2 * k) ** 2 * 8 / 1e9)
    return row


CROSS_N = (50, 100, 200, 500, 1000)
CROSS_DENSITY = (0.01, 0.05, 0.1, 0.2, 0.5)


def crossover(repeats, rng):
    """dense / sparse time per step on random graphs (each agent senses a random density (n-1)
    others): where the node's rule (algorithm.use_sparse) should switch."""
    table = []
    for k in CROSS_N:
        for density in CROSS_DENSITY:
            m = max(1, int(round(density * (k - 1))))
            rows = np.repeat(np.arange(k), m)
            cols = np.concatenate([(i + 1 + rng.choice(k - 1, m, replace=False)) % k for i in range(k)])
            s = sp.csr_matrix((np.full(rows.size, 1.0 / m), (rows, cols)), shape=(k, k))
            dense = s.toarray()
            p, b = rng.uniform(0, 11, (k, 2)), rng.normal(size=(k, 2))
            r = alg.rotation_2d(THETA)
            t = timed({'dense': lambda: alg.update(p, dense, b, H, r),
                       'sparse': lambda: alg.update(p, s, b, H, r)}, repeats)
            table.append({'n': k, 'density': density, 'edges': int(s.nnz), 'dense_s': t['dense'],
                          'sparse_s': t['sparse'], 'dense_over_sparse': t['dense'] / t['sparse'],
                          'rule_picks': 'sparse' if alg.use_sparse(k, s.nnz) else 'dense'})
    return table


def crossover_markdown(table):
    out = ['| n \\ edges / n² | %s |' % ' | '.join('%g' % d for d in CROSS_DENSITY),
           '|---:|' + '---:|' * len(CROSS_DENSITY)]
    for k in CROSS_N:
        cells = [c for c in table if c['n'] == k]
        out.append('| %d | %s |' % (k, ' | '.join('%s%.2f×%s' % (('**', c['dense_over_sparse'], '**')
                                                               if c['rule_picks'] == 'sparse' else
                                                               ('', c['dense_over_sparse'], ''))
                                                  for c in cells)))
    out.append('\nDense time ÷ sparse time per step on random graphs (above 1: sparse is faster); in '
               'bold where `algorithm.use_sparse` picks sparse (n ≥ %d and edges ≤ %g n²).'
               % (alg.SPARSE_MIN_AGENTS, alg.SPARSE_MAX_DENSITY))
    return '\n'.join(out)


def ratio(x):
    return '%.0f×' % x if x >= 10 else '%.2f×' % x


def us(s):
    return '%.0f' % (s * 1e6) if s >= 1e-4 else '%.1f' % (s * 1e6)


def markdown(rows):
    out = ['| graph | n | edges | report loop (µs/step) | dense (µs/step) | sparse (µs/step) | '
           'report ÷ sparse | dense ÷ sparse | node uses |',
           '|---|---:|---:|---:|---:|---:|---:|---:|---|']
    for r in rows:
        s = r['step_s']
        out.append('| %s | %d | %d | %s | %s | %s | %s | %s | %s |' % (
            r['graph'], r['n'], r['edges'], us(s['report']), us(s['dense']), us(s['sparse']),
            ratio(r['report_over_sparse']), ratio(r['dense_over_sparse']), r['node_picks']))
    out += ['', '| graph | n | b: report (np.kron) | b: dense | b: sparse | sparse step: A P | '
            'out-degrees | shape_error | report loop without np.append | reachability check (sparse) |',
            '|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|']
    for r in rows:
        b, q = r['b_s'], r['sparse_parts_s']
        out.append('| %s | %d | %s | %s | %s | %s | %s | %s | %s | %s |' % (
            r['graph'], r['n'], us(b['report']) if 'report' in b else 'not run (%s)' % r['b_report_skipped'],
            us(b['dense']), us(b['sparse']), us(q['A P (CSR product)']), us(q['out-degrees']),
            us(q['shape_error']), us(r['step_s']['report, preallocated']), us(q['reachability'])))
    out.append('\nTimes in µs per call (median of repeats). Largest difference between any two '
               'implementations\' results: %.1e.' % max(r['max_difference'] for r in rows))
    return '\n'.join(out)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--repeats', type=int, default=7)
    ap.add_argument('--json', metavar='FILE', help='also write the figures there')
    ap.add_argument('--quick', action='store_true', help='n up to 1,000 and 3 repeats')
    args = ap.parse_args()
    repeats = 3 if args.quick else args.repeats
    sizes = [4, 100, 1000] + ([] if args.quick else [10000])
    cases = [('complete', k, complete(k)) for k in sizes if k <= 1000]
    cases += [('ring, 4 nearest', k, ring(k)) for k in sizes if k >= 100]
    rng = np.random.default_rng(0)
    rows = []
    for graph, k, adjacency in cases:
        rows.append(one_case(graph, k, adjacency, repeats, rng))
        s = rows[-1]['step_s']
        print('%s, n=%d: report %s us, dense %s us, sparse %s us' % (graph, k, us(s['report']), us(s['dense']),
                                                                   us(s['sparse'])), file=sys.stderr, flush=True)
    cross = [] if args.quick else crossover(max(3, repeats // 2), rng)
    print(markdown(rows))
    if cross:
        print('\n' + crossover_markdown(cross))
    big = [r for r in rows if r['graph'].startswith('ring') and r['n'] in (1000, 10000)]
    aims = {}
    for r in big:
        if r['n'] == 10000:
            aims['sparse step at n=10,000 under 2 ms'] = r['step_s']['sparse'] < 2e-3
        if r['n'] == 1000:
            aims['sparse 50x the report loop at n=1,000'] = r['report_over_sparse'] >= 50
    print('\n%s, %d CPUs, load average %.2f, %d repeats. Aims: %s.' % (
        socket.gethostname(), os.cpu_count(), os.getloadavg()[0], repeats,
        '; '.join('%s: %s' % (k, 'met' if v else 'NOT met') for k, v in aims.items()) or 'not measured'))
    if args.json:
        with open(args.json, 'w') as f:
            json.dump({'bench': 'algorithm_step', 'repeats': repeats, 'rows': rows, 'aims_met': aims,
                       'crossover': cross, 'load_average': os.getloadavg()[0], 'markdown': markdown(rows),
                       'crossover_markdown': crossover_markdown(cross) if cross else ''}, f, indent=1)
    return 0


if __name__ == '__main__':
    sys.exit(main())
