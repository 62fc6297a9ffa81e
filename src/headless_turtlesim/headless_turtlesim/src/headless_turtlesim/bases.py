"""Robot base and localization models for the simulator (``~base``), with no ROS dependency.

``ideal`` (the default) is turtlesim exactly: the world does not use these models at all. A
named profile, or any figure set on its own, gives each turtle

- a ``BaseModel``: its commands reach the base a whole number of steps late (a FIFO), the base
  caps them, goes toward them no faster than its acceleration limits allow (per 16 ms step),
  and stops once its last command is older than its own command timeout (replacing turtlesim's
  1 s for that turtle);
- a ``PoseStream``: the pose the turtle's ``pose`` topic carries, sampled at its own rate (the
  first step at or after each multiple of 1/rate of simulated time), a whole number of steps
  late, with seeded Gaussian noise on x, y and theta.

Everything counts steps of the simulator, and the noise comes from a generator seeded from the
seed and the turtle's name, so a run gives the same poses at any real-time factor and load.
"""
import math
import zlib

import numpy as np

from headless_turtlesim.kinematics import DT, TIMEOUT, normalize_angle

INF = math.inf

# Every figure, in SI units. The parameter of the node that overrides each is in PARAMS.
FIGURES = ('latency', 'max_linear', 'max_angular', 'linear_accel', 'angular_accel', 'cmd_timeout',
           'pose_rate', 'pose_latency', 'pose_noise_xy', 'pose_noise_theta')
BASE_FIGURES = FIGURES[:6]
POSE_FIGURES = FIGURES[6:]

PARAMS = {'latency': 'base_latency', 'max_linear': 'base_max_linear', 'max_angular': 'base_max_angular',
          'linear_accel': 'base_linear_accel', 'angular_accel': 'base_angular_accel',
          'cmd_timeout': 'base_cmd_timeout', 'pose_rate': 'pose_rate', 'pose_latency': 'pose_latency',
          'pose_noise_xy': 'pose_noise_xy', 'pose_noise_theta': 'pose_noise_theta'}

# A lab's motion capture, shared by both TurtleBot profiles (doc: ../shared/reference/robots.md,
# "Localization"): vrpn_client_ros publishes at 100 Hz by default (`update_frequency`);
# OptiTrack cameras are 4-6 ms late and Crazyswarm warns above 35 ms, so 30 ms is a late but
# working system; Vicon's dynamic error is under 2 mm (Merriaux et al., Sensors 2017) and 5 mm
# is the robot-like stand-in tried in issue 24. The heading noise has no source: 0.01 rad
# (0.57 deg) is what 5 mm on markers some 0.1 m apart would give, an assumption.
# 100 Hz is above the simulator's 62.5 steps/s: the stream then gives every step's pose.
MOCAP = dict(pose_rate=100.0, pose_latency=0.030, pose_noise_xy=0.005, pose_noise_theta=0.01)

PROFILES = {
    # turtlesim exactly: no latency, no caps, no acceleration limit, turtlesim's 1 s timeout,
    # a pose every step, exact; holonomic (turtlesim reads linear.y).
    'ideal': dict(latency=0.0, max_linear=INF, max_angular=INF, linear_accel=INF, angular_accel=INF,
                  cmd_timeout=TIMEOUT, pose_rate=INF, pose_latency=0.0, pose_noise_xy=0.0,
                  pose_noise_theta=0.0, holonomic=True),
    # TurtleBot 2 (Kobuki), differential drive (linear.y ignored).
    'turtlebot2': dict(
        # no measured source: the 0.1 s of the robot-like stand-in tried in issue 24 (a 20 Hz
        # velocity smoother, cmd_vel_mux and the 50 Hz serial link to the base)
        latency=0.1,
        # 0.70 m/s, 180 deg/s [kobuki_documentation specifications.rst]
        max_linear=0.70, max_angular=math.pi,
        # the TurtleBot 2 bringup velocity smoother: 0.6 m/s^2, 5.4 rad/s^2 [turtlebot_bringup
        # param/defaults/smoother.yaml]; the driver's own limiter is off by default
        linear_accel=0.6, angular_accel=5.4,
        # the base stops 0.6 s after its last command [kobuki_node param/base.yaml, cmd_vel_timeout]
        cmd_timeout=0.6,
        holonomic=False, **MOCAP),
    # TurtleBot 3 Burger, differential drive (linear.y ignored).
    'turtlebot3': dict(
        # no measured source: as turtlebot2's (rosserial to the OpenCR board)
        latency=0.1,
        # the OpenCR firmware clamps at about 0.21 m/s and 2.63 rad/s [OpenCR turtlebot3_burger.h;
        # the manual says 0.22 m/s, 2.84 rad/s]
        max_linear=0.21, max_angular=2.63,
        # none in the firmware; the Burger's navigation (DWA) assumes 2.5 m/s^2, 3.2 rad/s^2
        # [turtlebot3_navigation param/dwa_local_planner_params_burger.yaml]
        linear_accel=2.5, angular_accel=3.2,
        # the base stops 0.5 s after its last command [OpenCR turtlebot3_core, firmware 1.2.3;
        # older firmware kept the last command: OpenCR PR #169]
        cmd_timeout=0.5,
        holonomic=False, **MOCAP),
}

# What each figure may be: (lowest, whether the lowest is allowed, whether inf is allowed).
LIMITS = {'latency': (0.0, True, False), 'max_linear': (0.0, False, True), 'max_angular': (0.0, False, True),
          'linear_accel': (0.0, False, True), 'angular_accel': (0.0, False, True),
          'cmd_timeout': (0.0, False, True), 'pose_rate': (0.0, False, True),
          'pose_latency': (0.0, True, False), 'pose_noise_xy': (0.0, True, False),
          'pose_noise_theta': (0.0, True, False)}


class BaseConfigError(ValueError):
    """A profile name or a figure the models cannot work with; the message names the parameter."""


def _number(value):
    if isinstance(value, bool):
        raise TypeError
    if isinstance(value, str):       # '.inf' and 'inf' from a launch file's param
        value = value.strip().lstrip('.')
    return float(value)


def check_figure(key, value):
    """``value`` of figure ``key`` as a float, or BaseConfigError naming its parameter."""
    low, low_ok, inf_ok = LIMITS[key]
    try:
        f = _number(value)
    except (TypeError, ValueError):
        f = None
    if f is None or math.isnan(f) or (math.isinf(f) and not (inf_ok and f > 0)) \
            or f < low or (f == low and not low_ok):
        raise BaseConfigError('~%s must be a number %s %g%s, got %r' % (
            PARAMS[key], '>=' if low_ok else '>', low, ' (inf: none)' if inf_ok else '', value))
    return f


def resolve(name, overrides=None):
    """The figures of profile ``name`` with ``overrides`` {figure: value} applied, checked."""
    if not isinstance(name, str) or name not in PROFILES:
        raise BaseConfigError('~base must be one of %s, got %r' % (', '.join(sorted(PROFILES)), name))
    fig = dict(PROFILES[name])
    for key, value in (overrides or {}).items():
        if key not in LIMITS:
            raise BaseConfigError('unknown base figure %r' % (key,))
        fig[key] = check_figure(key, value)
    return fig


def steps(seconds):
    """A latency in whole 16 ms steps (the nearest)."""
    return int(round(seconds / DT))


def base_is_ideal(fig):
    """True when the base figures are turtlesim's (the world then leaves the base alone)."""
    ideal = PROFILES['ideal']
    return all(steps(fig[k]) == 0 if k == 'latency' else fig[k] == ideal[k] for k in BASE_FIGURES) \
        and fig.get('holonomic', True)


def pose_is_ideal(fig):
    """True when the localization figures give turtlesim's pose every step, exact."""
    return (fig['pose_rate'] * DT >= 1.0 and steps(fig['pose_latency']) == 0
            and fig['pose_noise_xy'] == 0.0 and fig['pose_noise_theta'] == 0.0)


def describe(name, fig):
    """One line for the start-up log."""
    return ('base %s: commands %d steps late, caps %g m/s %g rad/s, accel %g m/s^2 %g rad/s^2, '
            'timeout %g s%s; poses at %s, %d steps late, noise %g m %g rad' % (
                name, steps(fig['latency']), fig['max_linear'], fig['max_angular'], fig['linear_accel'],
                fig['angular_accel'], fig['cmd_timeout'], '' if fig.get('holonomic', True) else ', linear.y ignored',
                'every step' if fig['pose_rate'] * DT >= 1.0 else '%g Hz' % fig['pose_rate'],
                steps(fig['pose_latency']), fig['pose_noise_xy'], fig['pose_noise_theta']))


def _toward(current, target, max_change):
    if target > current + max_change:
        return current + max_change
    if target < current - max_change:
        return current - max_change
    return target


def _cap(value, cap):
    return max(-cap, min(cap, value))


class BaseModel:
    """One turtle's base: command latency, caps, acceleration limits and command timeout."""

    def __init__(self, fig, dt=DT):
        self.delay = steps(fig['latency'])
        self.max_linear, self.max_angular = fig['max_linear'], fig['max_angular']
        self.dv, self.dw = fig['linear_accel'] * dt, fig['angular_accel'] * dt   # per step
        self.timeout = fig['cmd_timeout']
        self.holonomic = fig.get('holonomic', True)
        self.queue = []              # [(step due, vx, vy, w)], in order
        self.target = (0.0, 0.0, 0.0)
        self.received = None         # the clock's time when the base got its latest command
        self.vx = self.vy = self.w = 0.0

    def command(self, vx, vy, w, step):
        """A cmd_vel first applied at ``step``: it reaches the base ``delay`` steps later."""
        self.queue.append((step + self.delay, vx, vy, w))

    def step(self, step, now):
        """The (vx, vy, w) the base drives during ``step`` (at time ``now`` of the world's clock)."""
        q = self.queue
        while q and q[0][0] <= step:
            _, vx, vy, w = q.pop(0)
            self.target = (_cap(vx, self.max_linear), _cap(vy, self.max_linear) if self.holonomic else 0.0,
                           _cap(w, self.max_angular))
            self.received = now
        if self.received is not None and now - self.received > self.timeout:
            self.target = (0.0, 0.0, 0.0)
            self.received = None
        tx, ty, tw = self.target
        self.vx = _toward(self.vx, tx, self.dv)
        self.vy = _toward(self.vy, ty, self.dv)
        self.w = _toward(self.w, tw, self.dw)
        return self.vx, self.vy, self.w


def noise_rng(seed, name):
    """The noise generator of turtle ``name``: the same seed and name, the same sequence."""
    return np.random.default_rng([int(seed) & 0xffffffff, zlib.crc32(name.encode('utf-8'))])


class PoseStream:
    """One turtle's localization: poses sampled at a rate, delivered whole steps late, noisy."""

    def __init__(self, fig, seed, name, dt=DT):
        self.rate_dt = fig['pose_rate'] * dt     # samples per step (>= 1: every step)
        self.delay = steps(fig['pose_latency'])
        self.sigma = np.array([fig['pose_noise_xy'], fig['pose_noise_xy'], fig['pose_noise_theta']])
        self.noisy = bool(self.sigma.any())
        self.rng = noise_rng(seed, name)
        self.queue = []              # [(step due, pose, step sampled)]
        self.last = None             # the latest pose delivered
        self.last_sampled = None     # the step it was taken at (team_poses stamps it so)

    def sampled(self, step):
        """True if ``step`` takes a sample: the first step at or after each multiple of 1/rate."""
        if self.rate_dt >= 1.0:
            return True
        return math.floor(step * self.rate_dt + 1e-9) > math.floor((step - 1) * self.rate_dt + 1e-9)

    def step(self, step, pose):
        """``pose`` (x, y, theta, linear_velocity, angular_velocity) is the turtle's true pose
        after ``step``; returns the pose to publish at this step, or None."""
        if self.sampled(step):
            if self.noisy:
                n = self.rng.standard_normal(3) * self.sigma
                x, y, theta, lin, ang = pose
                pose = (x + float(n[0]), y + float(n[1]), float(normalize_angle(theta + float(n[2]))), lin, ang)
            self.queue.append((step + self.delay, pose, step))
        out = None
        q = self.queue
        while q and q[0][0] <= step:
            _, out, sampled = q.pop(0)
            self.last, self.last_sampled = out, sampled
        return out
