"""headless_turtlesim.bases: the base and localization models, step by step (no ROS)."""
import math

import numpy as np
import pytest

from headless_turtlesim import bases
from headless_turtlesim.bases import BaseModel, PoseStream, PROFILES, resolve
from headless_turtlesim.kinematics import DT, PI


def fig(**over):
    """ideal's figures with some changed."""
    return resolve('ideal', over)


def run(model, commands, n, dt=DT):
    """Drive ``model`` for n steps; commands {step: (vx, vy, w)}; [(vx, vy, w)] per step."""
    out = []
    for k in range(1, n + 1):
        if k in commands:
            model.command(*commands[k], k)
        out.append(model.step(k, k * dt))
    return out


# --- profiles -----------------------------------------------------------------------------------

def test_profiles_carry_the_cited_figures():
    tb2, tb3 = PROFILES['turtlebot2'], PROFILES['turtlebot3']
    assert (tb2['max_linear'], tb2['max_angular']) == (0.70, math.pi)        # Kobuki, 180 deg/s
    assert (tb2['linear_accel'], tb2['angular_accel']) == (0.6, 5.4)          # bringup smoother
    assert tb2['cmd_timeout'] == 0.6                                          # kobuki_node base.yaml
    assert (tb3['max_linear'], tb3['max_angular']) == (0.21, 2.63)            # OpenCR firmware clamps
    assert tb3['cmd_timeout'] == 0.5                                          # turtlebot3_core
    for p in (tb2, tb3):
        assert p['pose_rate'] == 100.0 and p['pose_latency'] == 0.030 and p['pose_noise_xy'] == 0.005
        assert not p['holonomic']
    for name, p in PROFILES.items():
        assert set(bases.FIGURES) <= set(p), name
        resolve(name)                                 # every profile passes its own checks


def test_ideal_is_turtlesim():
    ideal = resolve('ideal')
    assert bases.base_is_ideal(ideal) and bases.pose_is_ideal(ideal)
    assert ideal['cmd_timeout'] == 1.0
    for name in ('turtlebot2', 'turtlebot3'):
        assert not bases.base_is_ideal(PROFILES[name]) and not bases.pose_is_ideal(PROFILES[name])
    # one figure changes only its own model
    assert not bases.base_is_ideal(fig(latency=0.1)) and bases.pose_is_ideal(fig(latency=0.1))
    assert bases.base_is_ideal(fig(pose_noise_xy=0.01)) and not bases.pose_is_ideal(fig(pose_noise_xy=0.01))
    # a latency under half a step is no latency; a pose rate at or above the step rate is every step
    assert bases.base_is_ideal(fig(latency=0.007)) and bases.pose_is_ideal(fig(pose_rate=62.5))


def test_ideal_models_pass_everything_through():
    m = BaseModel(resolve('ideal'))
    cmds = {1: (0.3, -0.2, 1.0), 5: (-4.0, 0.0, -9.0)}
    out = run(m, cmds, 8)
    assert out[:4] == [(0.3, -0.2, 1.0)] * 4 and out[4:] == [(-4.0, 0.0, -9.0)] * 4
    s = PoseStream(resolve('ideal'), 0, 'turtle1')
    poses = [(k * 0.1, 1.0, 0.5, 0.2, 0.0) for k in range(10)]
    assert [s.step(k, p) for k, p in enumerate(poses, 1)] == poses


@pytest.mark.parametrize('bad', [
    ('latency', -0.1), ('latency', math.inf), ('max_linear', 0.0), ('max_linear', -1.0),
    ('max_angular', 'fast'), ('linear_accel', 0), ('angular_accel', float('nan')), ('cmd_timeout', 0.0),
    ('pose_rate', 0.0), ('pose_latency', -0.01), ('pose_noise_xy', -0.001), ('pose_noise_theta', math.inf),
    ('max_linear', True), ('linear_accel', None)])
def test_bad_values_are_refused_naming_the_parameter(bad):
    key, value = bad
    with pytest.raises(bases.BaseConfigError) as e:
        resolve('turtlebot2', {key: value})
    assert '~' + bases.PARAMS[key] in str(e.value)


def test_unknown_profile_is_refused():
    for name in ('turtlebot4', '', None, ['ideal']):
        with pytest.raises(bases.BaseConfigError, match='~base'):
            resolve(name)


def test_inf_and_strings_are_read():
    f = resolve('turtlebot3', {'linear_accel': 'inf', 'angular_accel': '.inf', 'max_linear': '0.2'})
    assert f['linear_accel'] == f['angular_accel'] == math.inf and f['max_linear'] == 0.2
    assert PROFILES['turtlebot3']['linear_accel'] == 2.5           # the profile itself is untouched


# --- the base -----------------------------------------------------------------------------------

def test_latency_is_exactly_its_steps():
    for latency, delay in ((0.1, 6), (0.016, 1), (0.048, 3), (0.0, 0)):
        m = BaseModel(fig(latency=latency))
        out = run(m, {10: (0.5, 0.0, 1.0)}, 30)
        first = next(k for k, (v, _, _) in enumerate(out, 1) if v != 0.0)
        assert first == 10 + delay, latency
        assert out[first - 1] == (0.5, 0.0, 1.0)


def test_latency_keeps_the_order_of_commands():
    m = BaseModel(fig(latency=0.032))          # 2 steps
    out = run(m, {1: (0.1, 0, 0), 2: (0.2, 0, 0), 3: (0.3, 0, 0)}, 6)
    assert [v for v, _, _ in out] == [0.0, 0.0, 0.1, 0.2, 0.3, 0.3]


@pytest.mark.parametrize('profile', ['turtlebot2', 'turtlebot3'])
def test_acceleration_limits_hold_step_by_step(profile):
    p = resolve(profile)
    m = BaseModel(p)
    rng = np.random.default_rng(3)
    cmds = {k: (float(rng.uniform(-2, 2)), 0.0, float(rng.uniform(-6, 6))) for k in range(1, 400, 7)}
    out = [(0.0, 0.0, 0.0)] + run(m, cmds, 400)
    dv = max(abs(b[0] - a[0]) for a, b in zip(out, out[1:]))
    dw = max(abs(b[2] - a[2]) for a, b in zip(out, out[1:]))
    assert dv <= p['linear_accel'] * DT + 1e-12 and dw <= p['angular_accel'] * DT + 1e-12
    assert dv == pytest.approx(p['linear_accel'] * DT) and dw == pytest.approx(p['angular_accel'] * DT)
    assert max(abs(v) for v, _, _ in out) <= p['max_linear'] and max(abs(w) for _, _, w in out) <= p['max_angular']
    assert all(vy == 0.0 for _, vy, _ in out)    # a differential base ignores linear.y


def test_ramp_reaches_the_target_in_the_expected_steps():
    m = BaseModel(fig(linear_accel=0.6))         # 0.0096 m/s per step
    out = run(m, {1: (0.3, 0.0, 0.0)}, 40)
    v = [o[0] for o in out]
    assert v[0] == pytest.approx(0.0096) and v[31] == 0.3 and v[30] < 0.3   # 0.3 / 0.0096 = 31.25 steps


def test_caps():
    m = BaseModel(fig(max_linear=0.21, max_angular=2.63))
    assert run(m, {1: (0.5, 0.0, -5.0)}, 1) == [(0.21, 0.0, -2.63)]


def test_command_timeout():
    m = BaseModel(fig(cmd_timeout=0.5))
    out = run(m, {1: (0.2, 0.0, 0.5)}, 60)
    # received at step 1 (t = 0.016): still driving at t - 0.016 <= 0.5, stopped after
    moving = [k for k, o in enumerate(out, 1) if o != (0.0, 0.0, 0.0)]
    assert moving == list(range(1, 33))             # step 32: 0.496 s old; step 33: 0.512 s
    # the timeout counts from when the base got the command (after the latency)
    m = BaseModel(fig(cmd_timeout=0.5, latency=0.096))
    moving = [k for k, o in enumerate(run(m, {1: (0.2, 0.0, 0.5)}, 60), 1) if o[0] != 0.0]
    assert moving == list(range(7, 39))
    # with an acceleration limit the base brakes at it
    m = BaseModel(fig(cmd_timeout=0.5, linear_accel=1.0))
    v = [o[0] for o in run(m, {1: (0.2, 0.0, 0.0)}, 60)]
    assert v[31] == pytest.approx(0.2) and v[32] == pytest.approx(0.2 - 0.016) and v[-1] == 0.0


def test_profile_timeout_replaces_turtlesims():
    m = BaseModel(resolve('turtlebot2'))
    out = run(m, {1: (0.1, 0.0, 0.0)}, 120)
    last = max(k for k, o in enumerate(out, 1) if o[0] == pytest.approx(0.1))
    # received at step 7 (6 steps late), 0.6 s then 0.6 / 0.016 = 37.5 steps: the last full step is 44
    assert last == 44


# --- the pose stream ----------------------------------------------------------------------------

def poses(n):
    return [(1.0 + 0.01 * k, 2.0, 0.1, 0.3, 0.0) for k in range(1, n + 1)]


def test_pose_latency_and_rate():
    s = PoseStream(fig(pose_latency=0.032, pose_rate=20.0), 0, 't')   # 2 steps; 20 Hz: every 3.125 steps
    out = [s.step(k, p) for k, p in enumerate(poses(200), 1)]
    got = [(k, o) for k, o in enumerate(out, 1) if o is not None]
    # one sample every 50 ms: 3.2 s hold 64, and the one of step 199 or 200 is still on its way
    assert len(got) == 63
    truth = poses(200)
    for k, o in got:
        assert o == truth[k - 3]                   # the pose of 2 steps earlier
    sampled = [k - 2 for k, _ in got]
    # each the first step at or after a multiple of 50 ms: 0.05, 0.10, ...
    assert sampled == [math.ceil(m * 0.05 / DT - 1e-9) for m in range(1, 64)]
    assert s.last == got[-1][1]


def test_noise_statistics_and_seed():
    f = fig(pose_noise_xy=0.005, pose_noise_theta=0.01)
    n = 20000
    truth = [(5.0, 5.0, 0.0, 0.0, 0.0)] * n
    s = PoseStream(f, 7, 'turtle0')
    out = np.array([s.step(k, p)[:3] for k, p in enumerate(truth, 1)])
    err = out - np.array([5.0, 5.0, 0.0])
    assert np.all(np.abs(err.mean(axis=0)) < 4 * np.array([0.005, 0.005, 0.01]) / math.sqrt(n))
    assert err[:, 0].std() == pytest.approx(0.005, rel=0.03)
    assert err[:, 1].std() == pytest.approx(0.005, rel=0.03)
    assert err[:, 2].std() == pytest.approx(0.01, rel=0.03)
    assert abs(np.corrcoef(err[:, 0], err[:, 1])[0, 1]) < 0.05
    again = PoseStream(f, 7, 'turtle0')
    assert np.array_equal([again.step(k, p)[:3] for k, p in enumerate(truth[:100], 1)], out[:100])
    other_seed = PoseStream(f, 8, 'turtle0')
    other_name = PoseStream(f, 7, 'turtle1')
    a = [other_seed.step(k, p)[0] for k, p in enumerate(truth[:20], 1)]
    b = [other_name.step(k, p)[0] for k, p in enumerate(truth[:20], 1)]
    assert a != list(out[:20, 0]) and b != list(out[:20, 0]) and a != b


def test_same_seed_same_sequence():
    f = resolve('turtlebot3')
    a, b = PoseStream(f, 3, 'turtle2'), PoseStream(f, 3, 'turtle2')
    pa = [a.step(k, p) for k, p in enumerate(poses(100), 1)]
    pb = [b.step(k, p) for k, p in enumerate(poses(100), 1)]
    assert pa == pb and pa[0] is None and pa[1] is None and pa[2] is not None


def test_noisy_heading_stays_in_turtlesims_range():
    s = PoseStream(fig(pose_noise_theta=0.5), 0, 't')
    th = [s.step(k, (1.0, 1.0, 3.14, 0.0, 0.0))[2] for k in range(1, 500)]
    assert all(-PI <= t < PI for t in th)
    assert min(th) < 0.0                           # some wrapped round


# --- wired into the world's step ----------------------------------------------------------------

class FakePub:
    def __init__(self):
        self.got = []

    def publish(self, m):
        self.got.append((m.x, m.y, m.theta, m.linear_velocity, m.angular_velocity))


class FakeTurtle:
    """What World.tick reads of a Turtle, without rospy's topics."""

    def __init__(self, name):
        from turtlesim.msg import Pose
        self.name, self.cmd, self.applied, self.teleports = name, None, None, []
        self.base = self.stream = self.pending = None
        self.pen_on, self.last_dot, self.last_warn = False, None, -math.inf
        self.pose_pub, self.color_pub, self.pose_msg = FakePub(), None, Pose()


class FakeInternals:
    @staticmethod
    def subscribed(pub):
        return pub is not None


class FakeHandoff:
    def drain(self):
        pass


def world_run(base, n=300, seed=0, force=False, every_ns=0):
    """Two turtles of a World with ``base`` figures (None: as before this module), driven by
    commands stamped on the world's clock; the poses their pose topics got. ``force``: both
    models are used even when the figures are ideal. ``every_ns``: ~publish_period (ns)."""
    from headless_turtlesim.pacing import publish_due
    from headless_turtlesim.world import World
    w = World(True, 1.0, [], FakeHandoff(), internals=FakeInternals(), base=base, noise_seed=seed)
    if force:
        w.base_fig = w.pose_fig = base
        w.models = True
    for k, name in enumerate(('turtle0', 'turtle1')):
        t = FakeTurtle(name)
        if w.base_fig is not None:
            t.base = BaseModel(w.base_fig)
        if w.pose_fig is not None:
            t.stream = PoseStream(w.pose_fig, seed, name)
        w.turtles.append(t)
        w.swarm.add(3.0 + k, 4.0, 0.3 * k, 0.0)
    for step in range(1, n + 1):
        w.step_count, w.sim_now = step, step * DT
        if step % 3 == 1 and step < 200:            # ~20 Hz; then silent: the timeouts act
            for k, t in enumerate(w.turtles):
                t.cmd = (0.5 + 0.1 * k, 0.1 * k, 1.2 - k * math.sin(step), w.sim_now)
        w.tick(w.sim_now, publish=publish_due(step, every_ns))
    return [t.pose_pub.got for t in w.turtles]


def test_world_ideal_is_bit_identical():
    plain = world_run(None)
    assert world_run(resolve('ideal')) == plain
    assert all(len(p) == 300 for p in plain)
    # the last command is 1 s (62.5 steps) old at step 263: turtlesim's timeout stopped them
    assert plain[0][-1][3] == 0.0 and plain[0][250][3] != 0.0
    # and the models themselves, given ideal's figures, change nothing either
    assert world_run(resolve('ideal'), force=True) == plain


def test_world_turtlebot2():
    got = world_run(resolve('turtlebot2'), seed=4)
    assert got == world_run(resolve('turtlebot2'), seed=4)           # deterministic
    assert got != world_run(resolve('turtlebot2'), seed=5)
    exact = world_run(resolve('turtlebot2', {'pose_noise_xy': 0.0, 'pose_noise_theta': 0.0}), n=340)
    for poses in exact:
        assert len(poses) == 340 - 2                # 100 Hz = every step, 2 steps late
        assert poses[0][3] == 0.0                    # the first command still on its way (6 steps)
        v = [p[3] for p in poses]
        assert max(v) <= 0.7 and max(abs(b - a) for a, b in zip(v, v[1:])) <= 0.6 * DT + 1e-12
        assert v[-1] == 0.0                          # 0.6 s timeout, then braking at 0.6 m/s^2
    # turtle1's linear.y (0.1) is ignored by a differential base: it moves along its heading only
    x, y, th = [np.array(c) for c in zip(*[p[:3] for p in exact[1]])]
    heading = np.arctan2(np.diff(y), np.diff(x))
    moved = np.hypot(np.diff(x), np.diff(y)) > 1e-9
    assert np.allclose(np.angle(np.exp(1j * (heading[moved] - th[1:][moved]))), 0.0, atol=1e-6)


@pytest.mark.parametrize('base', [None, 'turtlebot2'])
def test_world_publishing_once_per_period_gives_the_same_poses_at_those_steps(base):
    # ~publish_period 50 ms: the physics is the same, and each published pose is the one the
    # every-step run published at that step (the latest the pose stream gave)
    from headless_turtlesim.pacing import publish_due
    fig = None if base is None else resolve(base, {'pose_noise_xy': 0.0, 'pose_noise_theta': 0.0})
    every = world_run(fig)
    grid = world_run(fig, every_ns=50000000)
    due = [s for s in range(1, 301) if publish_due(s, 50000000)]
    assert len(due) == 97                        # 1 and the first step at or after each 50 ms
    for full, part in zip(every, grid):
        assert part == [full[s - 1 - (300 - len(full))] for s in due if s - 1 - (300 - len(full)) >= 0]


def test_the_step_that_applies_a_command_does_not_count_it_again_earlier():
    # A 20 Hz driver ticks at the /clock of step 25 (0.400 s) and next at step 29 (0.464 s):
    # four steps apart. Its command came while the simulator was at step 25, after /clock 25
    # and before that step's tick read its inputs (the callback's stamp: 25), so step 25's own
    # tick applies it. The pacer must then let the simulator reach step 29; counting the
    # command again at "the applying step minus one" (25 - 1 + 4 = 28) made it wait at 28 for
    # a command that only the tick at 29 sends (a 0.25 s creep each time: 52 in 23 s wall).
    from headless_turtlesim.pacing import Pacer
    from headless_turtlesim.world import World
    pacer = Pacer(0.05, DT, 1.0)
    w = World(True, 0.0, [], FakeHandoff(), pacer=pacer, internals=FakeInternals())
    t = FakeTurtle('turtle0')
    w.turtles.append(t)
    w.swarm.add(3.0, 4.0, 0.0, 0.0)
    w.step_count, w.sim_now = 25, 25 * DT
    t.cmd = (0.5, 0.0, 0.0, w.sim_now)
    pacer.commanded(t, 25)                        # what Turtle._on_cmd does
    w.tick(w.sim_now)                             # step 25's tick applies it
    assert t.applied is t.cmd
    assert [pacer.blockers(s) for s in (25, 26, 27, 28)] == [[], [], [], []]
    assert pacer.blockers(29) == [t]              # no further than one period past the command
