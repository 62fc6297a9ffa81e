"""ROS-free model of the whole loop, built from the workspace's own modules, with or without the
safety filter.

    formation_stabilization.algorithm.update   (equation 1) at 10 Hz: every agent's goal
    first_turn_then_move.control               at 20 Hz per turtle: wanted (v, w)
    formation_safety.central            (optional) on those commands, at the same ticks
    headless_turtlesim.kinematics.Swarm        turtlesim's 16 ms unicycle steps and wall clamp

A run is a list of steps (formation Z*, rotation theta); each is reached when the shape error
stays under ``tolerance`` for ``hold`` seconds, as the scenario node waits for it, and the next
step starts then. Timing differences from the live system (message latency, node phases) are
not modelled; bench/safety.py compares the model with a live series1.launch run.
"""
import math

import numpy as np

from first_turn_then_move.control import FirstTurnThenMove
from formation_stabilization import algorithm
from formation_safety import Blocked, SafetyFilter
from headless_turtlesim.kinematics import DT, WORLD, Swarm

ARENA = (0.0, 0.0, WORLD, WORLD)   # the simulator's world: the arena (xmin, ymin, xmax, ymax) of the model's runs
FORMATION_DT = 0.1   # s, the formation node's default 10 Hz
CONTROL_DT = 0.05    # s, first_turn_then_move's default 20 Hz


def run(start, adjacency, steps, safety=None, h=0.25, tolerance=0.1, hold=1.0, step_timeout=120.0,
        blocked_after=5.0, record=False):
    """Simulate one run from start poses (n, 3); ``safety`` a SafetyFilter or None.

    Returns a dict: ``reached`` (every step reached), ``took`` (seconds per reached step, as the
    scenario reports them), ``time`` (their sum), ``closest`` (closest approach of two centres,
    m), ``closest_pair``, ``wall`` (closest approach of a centre to a wall, m), ``blocked``
    ((t, robot) each time the filter held a robot that wanted to move for ``blocked_after`` s),
    ``stopped`` (filter steps with an infeasible QP), ``qps`` and, with ``record``, ``trajectory``
    (poses at every 16 ms step, (T, n, 3)).
    """
    start = np.asarray(start, float)
    n = len(start)
    a = np.asarray(adjacency, float)
    swarm = Swarm()
    for x, y, th in start:
        swarm.add(x, y, th, 0.0)
    ctrls = [FirstTurnThenMove() for _ in range(n)]
    monitor = Blocked(n, safety.look_ahead, after=blocked_after) if safety is not None else None
    qps0 = safety.qps if safety is not None else 0

    def poses():
        return np.array(swarm.poses())[:, :3]

    k_step, z, theta = 0, None, 0.0
    r = b = None
    goals = start[:, :2].copy()
    t, next_formation, next_control = 0.0, 0.0, 0.0
    step_started, below = 0.0, None
    took, blocked, stopped = [], [], 0
    closest, closest_pair, wall = math.inf, None, math.inf
    trajectory = [start.copy()] if record else None

    def select(k):
        zk, thk = steps[k]
        zk = np.asarray(zk, float)
        return zk, thk, algorithm.rotation_2d(thk), algorithm.b_matrix(a, zk)

    z, theta, r, b = select(0)
    while True:
        p = poses()
        if t >= next_formation - 1e-9:
            next_formation += FORMATION_DT
            goals = np.clip(algorithm.update(p[:, :2], a, b, h, r), 0.0, WORLD)
            err = algorithm.shape_error(p[:, :2], z, r)
            if err < tolerance:
                below = t if below is None else below
                if t - below >= hold:
                    took.append(below - step_started)
                    k_step += 1
                    if k_step == len(steps):
                        break
                    z, theta, r, b = select(k_step)
                    step_started, below = t, None
                    continue
            else:
                below = None
            if t - step_started > step_timeout:
                break
        if t >= next_control - 1e-9:
            next_control += CONTROL_DT
            wanted = np.array([c.step(p[i, 0], p[i, 1], p[i, 2], goals[i, 0], goals[i, 1])
                               for i, c in enumerate(ctrls)])
            cmd = wanted
            if safety is not None:
                res = safety.filter(p, wanted, now=t)
                cmd = res.cmd
                stopped += bool(res.stopped)
                blocked.extend((round(t, 3), k) for k in monitor.update(t, p, wanted, cmd))
            for i in range(n):
                swarm.command(i, cmd[i, 0], 0.0, cmd[i, 1], t)
        t += DT
        swarm.step(t)
        p = poses()
        d, i, j = SafetyFilter.closest_approach(p)
        if d < closest:
            closest, closest_pair = d, (i, j)
        wall = min(wall, float(np.min(np.concatenate((p[:, :2], WORLD - p[:, :2])))))
        if record:
            trajectory.append(p)
    out = dict(reached=len(took) == len(steps), took=took, time=float(sum(took)), closest=closest,
               closest_pair=closest_pair, wall=wall, blocked=blocked, stopped=stopped,
               qps=(safety.qps - qps0) if safety is not None else 0)
    if record:
        out['trajectory'] = np.array(trajectory)
    return out
