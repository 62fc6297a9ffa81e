"""One agent of the distributed formation (formation_agent), ROS-free: what a robot must know of
the configuration, and its own update of equation (1) from its neighbours' positions.

A robot on its own machine knows its name, its neighbours' names and weights (its row of A),
h and the timing parameters: ``agent_params`` cuts exactly that out of a whole formation config.
The formation itself (Z*, theta) comes at run time from the coordinator's latched topic; the
agent keeps its own row of b (``algorithm.agent_b``) and computes its goal with
``algorithm.agent_update`` on the latest neighbour positions it has, relative to its own.
"""
import math

import numpy as np
from formation_common import params as checks
from formation_common import silence

from . import algorithm, config
from .pause import Hold

DIM = 2
# The agent's parameters: those it shares with the central node take its defaults.
DEFAULTS = {'h': config.DEFAULTS['h'], 'rate': config.DEFAULTS['rate'],
            'stale_timeout': config.DEFAULTS['stale_timeout'], 'frame_id': config.DEFAULTS['frame_id'],
            'workspace': None, 'jitter': 0.0, 'seed': None}


class AgentConfig:
    """A validated agent configuration (see ``agent_config``)."""

    def __init__(self, name, neighbours, h, rate, stale_timeout, frame_id, workspace, jitter, seed):
        self.name = name
        self.neighbours = neighbours       # {name: a_ij > 0}
        self.h = h
        self.rate = rate
        self.stale_timeout = stale_timeout
        self.frame_id = frame_id
        self.workspace = workspace
        self.jitter = jitter
        self.seed = seed


def agent_config(name, params):
    """Validates a formation_agent's private parameters (a dict without '~'); ConfigError names
    the parameter. ``neighbours`` maps each neighbour's name to its weight a_ij > 0 (empty: the
    agent anchors the formation, it holds its position)."""
    config.need('agent', checks.base_name(name))
    if 'neighbours' not in params:
        raise config.ConfigError('neighbours', 'missing (required parameter: {name: weight})')
    nb = params['neighbours']
    if not isinstance(nb, dict):
        raise config.ConfigError('neighbours', 'must be a map {name: weight}, got %r' % (nb,))
    weights = {}
    for j, w in nb.items():
        reason = checks.base_name(j)
        if reason is not None:
            raise config.ConfigError('neighbours', 'a neighbour ' + reason)
        if j == name:
            raise config.ConfigError('neighbours', 'an agent is not its own neighbour (%s)' % j)
        weights[j] = config.number('neighbours/%s' % j, w, above=0.0)
    get = {k: params.get(k, DEFAULTS[k]) for k in DEFAULTS}
    seed = get['seed']
    if seed is not None:
        config.need('seed', checks.integer(seed, at_least=0))
    return AgentConfig(
        name=name, neighbours=weights,
        h=config.number('h', get['h'], above=0.0, below=1.0),
        rate=config.number('rate', get['rate'], above=0.0),
        stale_timeout=config.number('stale_timeout', get['stale_timeout'], above=0.0),
        frame_id=config.frame_id(get['frame_id']), workspace=config.workspace(get['workspace']),
        jitter=config.number('jitter', get['jitter'], at_least=0.0, below=1.0),
        seed=seed)


def agent_params(cfg):
    """{agent: its formation_agent parameters} cut from a validated ``config.Config``: its row of A
    as {neighbour: weight}, and h, rate, stale_timeout, frame_id (and the workspace, when the
    config sets one). No agent is given the matrices or the formations."""
    out = {}
    for i, name in enumerate(cfg.agents):
        row = algorithm.neighbour_weights(cfg.adjacency, i)
        p = {'neighbours': {cfg.agents[j]: w for j, w in row.items()}, 'h': cfg.h, 'rate': cfg.rate,
             'stale_timeout': cfg.stale_timeout, 'frame_id': cfg.frame_id}
        if cfg.workspace is not None:
            p['workspace'] = list(cfg.workspace)
        out[name] = p
    return out


class Agent:
    """One agent's state: its own and its neighbours' latest positions (with their times, in
    seconds), the formation it follows, and its goal by ``agent_update``."""

    def __init__(self, cfg):
        self.cfg = cfg
        self.positions = {}
        self.latest = silence.Latest(cfg.stale_timeout)   # each one's latest pose's times
        self.b = None               # this agent's row of b, once a formation is known
        self.r = None
        self.formation = None       # (name, theta, change)
        self.hold = Hold()          # the coordinator's pause (~set_paused): held where it was

    @property
    def sensed(self):
        """The agents whose poses this one uses: itself, then its neighbours."""
        return [self.cfg.name] + sorted(self.cfg.neighbours)

    def pose(self, who, x, y, stamp, wall=None):
        """The latest pose of ``who`` (this agent or a neighbour), come at wall time ``wall``
        (default: stamp); returns the previous stamp when this one is older (taken anyway, like
        the central node), else None."""
        self.positions[who] = np.array([x, y], dtype=float)
        last = self.latest.note(who, stamp, wall)
        return last if last is not None and stamp < last else None

    def forget(self):
        """Drops every pose (ROS time went backwards)."""
        self.positions.clear()
        self.latest.forget()
        self.hold.forget()

    def set_paused(self, paused):
        """The coordinator paused (True: hold where this robot is now, or where it is first
        seen) or resumed (False) the formation."""
        if paused:
            me = self.cfg.name
            self.hold.pause({me: self.positions[me]} if me in self.positions else {})
        else:
            self.hold.resume()

    def follow(self, name, theta, agents, positions, change):
        """Takes a formation: its own slot and its neighbours' out of Z* (row-major n x 2 in the
        order of ``agents``). Returns None, or why the formation cannot be followed (the previous
        one is kept)."""
        agents = list(agents)
        positions = list(positions)
        if len(positions) != DIM * len(agents):
            return 'it has %d values for %d agents (expected %d)' % (len(positions), len(agents), DIM * len(agents))
        if not all(math.isfinite(v) for v in positions) or not math.isfinite(theta):
            return 'it has non-finite values'
        missing = [a for a in self.sensed if a not in agents]
        if missing:
            return 'it has no slot for %s' % ', '.join(missing)
        z = {a: np.array(positions[DIM * k:DIM * k + DIM], dtype=float) for k, a in enumerate(agents)}
        self.b = algorithm.agent_b(z[self.cfg.name], z, self.cfg.neighbours)
        self.r = algorithm.rotation_2d(theta)
        self.formation = (name, theta, change)
        return None

    def waiting(self):
        """The agents (this one or neighbours) whose pose has not come yet."""
        return [a for a in self.sensed if a not in self.latest]

    def silent(self, now, wall=None):
        """[(agent, seconds since its last pose)] of the sensed agents silent at ROS time ``now``
        and wall time ``wall`` (default now): over ``stale_timeout`` in both
        (formation_common.silence)."""
        return self.latest.silent(self.sensed, now, wall)

    def goal(self, now, wall=None):
        """(goal, clamped) from the latest data, or (None, None) when a formation or a pose is
        missing or a pose is stale (see ``waiting`` and ``silent``). Paused: the hold, which
        needs only this robot's own fresh pose."""
        if self.hold.paused:
            name = self.cfg.name
            if name not in self.latest or self.latest.silent([name], now, wall):
                return None, None
            return self.hold.goal(name, self.positions[name]), False
        if self.b is None or self.waiting() or self.silent(now, wall):
            return None, None
        me = self.positions[self.cfg.name]
        relative = {j: self.positions[j] - me for j in self.cfg.neighbours}
        g = algorithm.agent_update(me, relative, self.cfg.neighbours, self.b, self.cfg.h, self.r)
        c = config.clamp_goals(g, self.cfg.workspace)
        return c, bool((c != g).any())

    def next_period(self, rng):
        """Seconds to the next update: 1 / rate, stretched by a uniform factor in
        [1 - jitter, 1 + jitter]."""
        base = 1.0 / self.cfg.rate
        if self.cfg.jitter == 0.0:
            return base
        return base * (1.0 + rng.uniform(-self.cfg.jitter, self.cfg.jitter))
