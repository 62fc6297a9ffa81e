"""ROS-free model of the whole loop, built from the workspace's own modules, with or without the
safety filter.

    formation_stabilization.algorithm.update   (equation 1) at 10 Hz: every agent's goal
    first_turn_then_move.control               at 20 Hz per turtle: wanted (v, w)
    formation_safety.central            (optional) on those commands, at the same ticks
    headless_turtlesim.kinematics.Swarm        turtlesim's 16 ms unicycle steps and wall clamp
    headless_turtlesim.bases                   (optional, ``base``) each turtle's base (command
                                               latency, caps, acceleration limits, timeout) and
                                               localization (rate, latency, noise), as the
                                               simulator's ~base runs them

A run is a list of steps (formation Z*, rotation theta); each is reached when the shape error
stays under ``tolerance`` for ``hold`` seconds, as the scenario node waits for it, and the next
step starts then. Timing differences from the live system (message latency, node phases) are
not modelled; bench/safety.py compares the model with a live series1.launch run.
"""
import math

import numpy as np

from first_turn_then_move.control import FirstTurnThenMove
from formation_stabilization import algorithm, config
from formation_safety import Blocked, SafetyFilter
from headless_turtlesim import bases as base_models
from headless_turtlesim.kinematics import DT, WORLD, Swarm

ARENA = (0.0, 0.0, WORLD, WORLD)   # the simulator's world: the arena (xmin, ymin, xmax, ymax) of the model's runs
FORMATION_DT = 0.1   # s, the formation node's default 10 Hz
CONTROL_DT = 0.05    # s, first_turn_then_move's default 20 Hz


def run(start, adjacency, steps, safety=None, h=0.25, tolerance=0.1, hold=1.0, step_timeout=120.0,
        blocked_after=5.0, record=False, base=None, seed=0, control=None, world=WORLD):
    """Simulate one run from start poses (n, 3); ``safety`` a SafetyFilter or None.

    ``base`` None or 'ideal': turtlesim's kinematics exactly; a profile name of
    headless_turtlesim.bases ('turtlebot2', 'turtlebot3') or its figures (a dict): every turtle
    gets that base and localization, seeded with ``seed`` and its name (turtle<i>) as the
    simulator does, and the formation, the controllers and the filter see the localization's
    poses (late, noisy; the filter with their ages) while the closest approach is measured on
    the true ones. ``control`` {param: value} for every controller (the profile's caps:
    config/base/<profile>.yaml).

    Returns a dict: ``reached`` (every step reached), ``took`` (seconds per reached step, as the
    scenario reports them), ``time`` (their sum), ``closest`` (closest approach of two centres,
    m), ``closest_pair``, ``wall`` (closest approach of a centre to a wall, m), ``blocked``
    ((t, robot) each time the filter held a robot that wanted to move for ``blocked_after`` s),
    ``stopped`` (filter steps with an infeasible QP), ``qps`` and, with ``record``, ``trajectory``
    (poses at every 16 ms step, (T, n, 3)).

    ``world`` m, the side of the square world and arena (default turtlesim's): a team that does
    not fit turtlesim's world (fifty turtles on a circle) runs in a larger one; the filter's own
    world is the caller's to give it.
    """
    start = np.asarray(start, float)
    n = len(start)
    a = np.asarray(adjacency, float)
    swarm = Swarm(world)
    arena = (0.0, 0.0, world, world)
    for x, y, th in start:
        swarm.add(x, y, th, 0.0)
    ctrls = [FirstTurnThenMove(**(control or {})) for _ in range(n)]
    fig = base_models.resolve(base) if isinstance(base, str) else base
    if fig is not None and base_models.base_is_ideal(fig) and base_models.pose_is_ideal(fig):
        fig = None
    models = streams = None
    if fig is not None:
        models = [base_models.BaseModel(fig) for _ in range(n)]
        streams = [base_models.PoseStream(fig, seed, 'turtle%d' % i) for i in range(n)]
    k_sim = 0   # simulator steps so far
    monitor = Blocked(n, safety.look_ahead, after=blocked_after) if safety is not None else None
    qps0 = safety.qps if safety is not None else 0

    def poses():
        return np.array(swarm.poses())[:, :3]

    def seen():
        """The poses the nodes see and their ages (s): the localization's latest (the true pose
        before its first), or the true poses without a model."""
        if streams is None:
            return poses(), None
        true = swarm.poses()
        out = np.array([s.last[:3] if s.last is not None else true[i][:3] for i, s in enumerate(streams)])
        ages = np.array([(k_sim - s.last_sampled) * DT if s.last is not None else 0.0 for s in streams])
        return out, ages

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
        p, ages = seen()
        if t >= next_formation - 1e-9:
            next_formation += FORMATION_DT
            goals = config.clamp_goals(algorithm.update(p[:, :2], a, b, h, r), arena)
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
                res = safety.filter(p, wanted, now=t) if ages is None else safety.filter(p, wanted, now=t, ages=ages)
                cmd = res.cmd
                stopped += bool(res.stopped)
                blocked.extend((round(t, 3), k) for k in monitor.update(t, p, wanted, cmd))
            for i in range(n):
                if models is None:
                    swarm.command(i, cmd[i, 0], 0.0, cmd[i, 1], t)
                else:
                    models[i].command(cmd[i, 0], 0.0, cmd[i, 1], k_sim)
        if models is not None:
            for i, m in enumerate(models):
                swarm.vx[i], swarm.vy[i], swarm.w[i] = m.step(k_sim, t)
                swarm.last_cmd[i] = t
        t += DT
        swarm.step(t)
        if streams is not None:
            for i, (st, tp) in enumerate(zip(streams, swarm.poses())):
                st.step(k_sim, tp)
        k_sim += 1
        p = poses()
        d, i, j = SafetyFilter.closest_approach(p)
        if d < closest:
            closest, closest_pair = d, (i, j)
        wall = min(wall, float(np.min(np.concatenate((p[:, :2], world - p[:, :2])))))
        if record:
            trajectory.append(p)
    out = dict(reached=len(took) == len(steps), took=took, time=float(sum(took)), closest=closest,
               closest_pair=closest_pair, wall=wall, blocked=blocked, stopped=stopped,
               qps=(safety.qps - qps0) if safety is not None else 0)
    if record:
        out['trajectory'] = np.array(trajectory)
    return out
