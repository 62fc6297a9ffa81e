"""The rospy node: turtlesim's topics, services and parameters around the ROS-free world model."""
import collections
import math
import os
import random
import threading
import time

import rospkg
import rospy
from geometry_msgs.msg import Twist
from rosgraph_msgs.msg import Clock
from std_srvs.srv import Empty, EmptyResponse, Trigger, TriggerResponse
from turtlesim.msg import Color, Pose
from turtlesim.srv import (Kill, KillResponse, SetPen, SetPenResponse, Spawn, SpawnResponse,
                           TeleportAbsolute, TeleportAbsoluteResponse, TeleportRelative,
                           TeleportRelativeResponse)

from headless_turtlesim import png
from headless_turtlesim.kinematics import CENTER, DT, WALL_WARNING, WORLD, Swarm, valid
from headless_turtlesim.pacing import Pacer
from headless_turtlesim.rospy_internals import Internals
from headless_turtlesim.raster import DEFAULT_BACKGROUND, DEFAULT_PEN, DEFAULT_WIDTH, Canvas

SPAWN_MARGIN = 1.0    # metres kept free along the walls by ~random_spawn


class ConfigError(Exception):
    """A private parameter the node cannot work with."""


def name_error(name):
    """Why roscpp's NodeHandle would refuse this turtle name, or None if it is a legal name."""
    def ok(c, first):
        return ('a' <= c <= 'z' or 'A' <= c <= 'Z' or c in '/~' if first
                else 'a' <= c <= 'z' or 'A' <= c <= 'Z' or '0' <= c <= '9' or c in '_/')
    for k, c in enumerate(name):
        if not ok(c, k == 0):
            return ('Character [%s] at element [%d] is not valid in Graph Resource Name [%s].  '
                    'Valid characters are a-z, A-Z, 0-9, / and _.' % (c, k, name))
    return None


class Turtle:
    """One turtle's ROS interface and pen; its kinematic state lives in the simulator's Swarm."""

    def __init__(self, sim, name):
        self.name = name
        self.pen_on = True
        self.pen = DEFAULT_PEN
        self.width = DEFAULT_WIDTH
        self.teleports = []          # filled and emptied by the step thread only
        self.cmd = None              # latest (vx, vy, w, t), one atomic assignment by the callback
        self.applied = None
        self.last_dot = None         # pixel where the pen last stamped, to skip redrawing it
        self.last_warn = -math.inf
        self.alive = True
        self.pose_msg = Pose()
        self.color_msg = Color()
        # On wall time, turtlesim's queue of 1. Under sim time, lockstep (see Simulator.__init__):
        # every pose reaches every subscriber, and one that cannot keep up slows simulated time
        # instead of losing poses; a queued publisher also cost 4x the step rate with subscribers.
        if sim.sim_time:
            self.pose_pub = sim.internals.unqueued_publisher(name + '/pose', Pose)
            self.color_pub = sim.internals.unqueued_publisher(name + '/color_sensor', Color)
        else:
            self.pose_pub = rospy.Publisher(name + '/pose', Pose, queue_size=1)
            self.color_pub = rospy.Publisher(name + '/color_sensor', Color, queue_size=1)
        self.cmd_sub = rospy.Subscriber(name + '/cmd_vel', Twist, self._on_cmd, sim, queue_size=1)
        self.services = [
            rospy.Service(name + '/set_pen', SetPen, lambda req: sim.set_pen(self, req)),
            rospy.Service(name + '/teleport_absolute', TeleportAbsolute,
                          lambda req: sim.teleport(self, 'absolute', req)),
            rospy.Service(name + '/teleport_relative', TeleportRelative,
                          lambda req: sim.teleport(self, 'relative', req)),
        ]

    def _on_cmd(self, msg, sim):
        vx, vy, w = msg.linear.x, msg.linear.y, msg.angular.z
        if not valid(vx, vy, w):
            rospy.logwarn_throttle(1.0, 'Ignoring cmd_vel for [%s] with a non-finite or absurd value '
                                   '(linear.x=%g, linear.y=%g, angular.z=%g)' % (self.name, vx, vy, w))
            return
        self.cmd = (vx, vy, w, sim.now())
        if sim.pacer is not None:
            sim.pacer.commanded(self, sim.step_count)

    def close(self):
        """Withdraw every topic and service of this turtle."""
        self.alive = False
        self.cmd_sub.unregister()
        self.pose_pub.unregister()
        self.color_pub.unregister()
        for s in self.services:
            s.shutdown()


class Request:
    """Work a ROS callback hands to the step thread, which runs it between two ticks."""

    def __init__(self, fn):
        self.fn, self.done, self.result, self.error = fn, threading.Event(), None, None


class Simulator:
    """turtlesim's frame: the turtles, the canvas, the services and the tick loop."""

    def __init__(self, sim_time, real_time_factor, snapshot_path, initial, pace=0.0, pace_timeout=1.0,
                 internals=None):
        self.sim_time = sim_time
        self.internals = internals or Internals()
        # Pacing (sim time only): no step more than `pace` past any driven turtle's last command.
        self.pacer = Pacer(pace, DT, pace_timeout) if sim_time and pace > 0 else None
        self.factor = real_time_factor
        self.snapshot_path = snapshot_path
        self.initial = initial
        self.swarm = Swarm()
        self.canvas = Canvas()
        self.turtles = []            # index i matches the swarm's index i
        self.id_counter = 0
        self.requests = collections.deque()
        self.stop = threading.Event()
        self.step_count = 0
        self.sim_now = 0.0
        # Under sim time a throttled copy of the wall warning is enough; at real time it is per tick.
        self.warn_period = 1.0 if sim_time and real_time_factor != 1.0 else 0.0
        self.clock_pub = None
        if sim_time:
            # Synchronous on purpose: a queued publisher hands every /clock message to a writer
            # thread per subscriber and yields the GIL (time.sleep(0)) each time, which halved the
            # step rate. The price: a subscriber that stops reading without disconnecting stalls
            # the simulation once its socket buffer is full (sim time then waits for it).
            self.clock_pub = self.internals.unqueued_publisher('/clock', Clock)
        self.clock_msg = Clock()
        self.thread = threading.Thread(target=self._loop, name='turtlesim_step', daemon=True)

    # -- time --------------------------------------------------------------------------------
    def now(self):
        """The clock the command timeout counts: simulated seconds, or wall time as turtlesim."""
        return self.sim_now if self.sim_time else time.monotonic()

    # -- running requests on the step thread --------------------------------------------------
    def _call(self, fn):
        req = Request(fn)
        self.requests.append(req)
        if self.pacer is not None:
            self.pacer.wake()           # a paced step thread runs requests while it waits
        while not req.done.wait(0.1):
            if self.stop.is_set() or rospy.is_shutdown():
                raise rospy.ServiceException('turtlesim is shutting down')
        if req.error is not None:
            raise req.error
        return req.result

    def _drain(self):
        while self.requests:
            req = self.requests.popleft()
            try:
                req.result = req.fn()
            except Exception as e:          # handed back to the service caller
                req.error = e
            req.done.set()

    # -- world operations (step thread) -------------------------------------------------------
    def _has(self, name):
        return any(t.name == name for t in self.turtles)

    def spawn_turtle(self, name, x, y, theta):
        """turtlesim's spawnTurtle: the name it got, or '' if the name is taken."""
        if not name:
            while True:
                self.id_counter += 1
                name = 'turtle%d' % self.id_counter
                if not self._has(name):
                    break
        elif self._has(name):
            return ''
        why = name_error(name)
        if why:
            rospy.logerr('Exception thrown while processing service call: %s' % why)
            raise rospy.ServiceException(why)
        self.turtles.append(Turtle(self, name))
        self.swarm.add(x, y, theta, self.now())
        rospy.loginfo('Spawning turtle [%s] at x=[%f], y=[%f], theta=[%f]' % (name, x, y, theta))
        return name

    def kill_turtle(self, name):
        """Remove a turtle; False if there is none of that name."""
        for i, t in enumerate(self.turtles):
            if t.name == name:
                self.turtles.pop(i)
                self.swarm.remove(i)
                t.close()
                if self.pacer is not None:
                    self.pacer.forget(t)
                return True
        return False

    def clear(self):
        """turtlesim's clear(): re-read ~background_* and fill the canvas."""
        rgb = []
        for c, default in zip('rgb', DEFAULT_BACKGROUND):
            v = rospy.get_param('~background_' + c, default)
            try:
                v = int(v)
            except (TypeError, ValueError):
                rospy.logwarn('~background_%s is not an integer (%r): using %d' % (c, v, default))
                v = default
            if not 0 <= v <= 255:
                rospy.logwarn('~background_%s=%d is outside 0..255: clamped' % (c, v))
                v = min(255, max(0, v))
            rgb.append(v)
        self.canvas.clear(tuple(rgb))
        for t in self.turtles:
            t.last_dot = None

    def spawn_initial(self):
        """The start-up turtles: ~spawn and ~random_spawn if given, else turtle1 at the centre."""
        for name, x, y, theta in self.initial or [('', CENTER, CENTER, 0.0)]:
            if not self.spawn_turtle(name, x, y, theta):
                rospy.logerr('A turtled named [%s] already exists' % name)

    # -- service callbacks (rospy threads) ----------------------------------------------------
    def on_spawn(self, req):
        if not valid(req.x, req.y, req.theta):
            rospy.logerr('Refusing to spawn [%s] at a non-finite or absurd pose (x=%g, y=%g, theta=%g)'
                         % (req.name, req.x, req.y, req.theta))
            raise rospy.ServiceException('spawn pose must be finite numbers')

        def run():
            name = self.spawn_turtle(req.name, req.x, req.y, req.theta)
            if not name:
                rospy.logerr('A turtled named [%s] already exists' % req.name)
                raise rospy.ServiceException('A turtle named [%s] already exists' % req.name)
            return SpawnResponse(name)
        return self._call(run)

    def on_kill(self, req):
        def run():
            if not self.kill_turtle(req.name):
                rospy.logerr('Tried to kill turtle [%s], which does not exist' % req.name)
                raise rospy.ServiceException('no turtle named [%s]' % req.name)
            return KillResponse()
        return self._call(run)

    def on_clear(self, _req):
        def run():
            rospy.loginfo('Clearing turtlesim.')
            self.clear()
            return EmptyResponse()
        return self._call(run)

    def on_reset(self, _req):
        def run():
            rospy.loginfo('Resetting turtlesim.')
            for t in list(self.turtles):
                self.kill_turtle(t.name)
            self.id_counter = 0
            self.spawn_turtle('', CENTER, CENTER, 0.0)
            self.clear()
            return EmptyResponse()
        return self._call(run)

    def set_pen(self, turtle, req):
        def run():
            if not turtle.alive:
                raise rospy.ServiceException('turtle [%s] was killed' % turtle.name)
            turtle.pen_on = not req.off
            if req.off:
                return SetPenResponse()
            turtle.pen = (req.r, req.g, req.b)
            turtle.width = req.width if req.width != 0 else 1   # Qt's QPen default width
            turtle.last_dot = None
            return SetPenResponse()
        return self._call(run)

    def teleport(self, turtle, kind, req):
        args = (req.x, req.y, req.theta) if kind == 'absolute' else (req.linear, req.angular)
        if not valid(*args):
            rospy.logerr('Refusing teleport_%s of [%s] with a non-finite or absurd value %s'
                         % (kind, turtle.name, args))
            raise rospy.ServiceException('teleport arguments must be finite numbers')

        def run():
            if not turtle.alive:
                raise rospy.ServiceException('turtle [%s] was killed' % turtle.name)
            turtle.teleports.append((kind, args))
            return TeleportAbsoluteResponse() if kind == 'absolute' else TeleportRelativeResponse()
        return self._call(run)

    def on_snapshot(self, _req):
        image = self._call(self.picture)
        try:
            png.write(self.snapshot_path, image)
        except OSError as e:
            rospy.logerr('Could not write snapshot %s: %s' % (self.snapshot_path, e))
            return TriggerResponse(False, str(e))
        rospy.loginfo('Wrote snapshot %s' % self.snapshot_path)
        return TriggerResponse(True, self.snapshot_path)

    def picture(self):
        """The canvas with every turtle drawn on it (an RGB array)."""
        sw = self.swarm
        return self.canvas.with_turtles(zip(sw.x.tolist(), sw.yq.tolist(), sw.theta.tolist()))

    # -- the tick ------------------------------------------------------------------------------
    def tick(self, now):
        """One turtlesim update: inputs, teleports, timeout, integration, clamping, publishing, pens."""
        self._drain()
        sw, canvas, turtles = self.swarm, self.canvas, self.turtles
        for i, t in enumerate(turtles):
            cmd = t.cmd
            if cmd is not t.applied:
                t.applied = cmd
                sw.command(i, *cmd)
                if self.pacer is not None and cmd is not None:
                    # counted from the step before the one that first applies it (the callback's
                    # stamp may be one step later when it raced the step thread)
                    self.pacer.commanded(t, self.step_count - 1)
            if t.teleports:
                for kind, args in t.teleports:
                    x0, y0 = sw.x[i], sw.yq[i]
                    if kind == 'absolute':
                        sw.teleport_absolute(i, *args)
                    else:
                        sw.teleport_relative(i, *args)
                    if t.pen_on:
                        t.last_dot = canvas.line(x0, y0, sw.x[i], sw.yq[i], t.width, t.pen)
                t.teleports = []
        x_old, y_old = sw.x.copy(), sw.yq.copy()
        hits = sw.step(now)
        if hits:
            wall = time.monotonic()
            for i, x, yq in hits:
                t = turtles[i]
                if wall - t.last_warn >= self.warn_period:
                    t.last_warn = wall
                    rospy.logwarn(WALL_WARNING % (x, yq))
        xs, yqs = sw.x.tolist(), sw.yq.tolist()
        subscribed = self.internals.subscribed   # publish() costs ~20 us even to nobody
        for i, (t, p) in enumerate(zip(turtles, sw.poses())):
            if subscribed(t.pose_pub):
                m = t.pose_msg
                m.x, m.y, m.theta, m.linear_velocity, m.angular_velocity = p
                t.pose_pub.publish(m)
            if subscribed(t.color_pub):
                c = t.color_msg
                c.r, c.g, c.b = canvas.pixel(xs[i], yqs[i])
                t.color_pub.publish(c)
            if t.pen_on and (xs[i] != x_old[i] or yqs[i] != y_old[i]):
                t.last_dot = canvas.line(x_old[i], y_old[i], xs[i], yqs[i], t.width, t.pen,
                                         skip=t.last_dot)

    def _loop(self):
        # Developer aid (bench/sim_rtf.py --profile): cProfile only sees the thread it runs in.
        prof_path = os.environ.get('HEADLESS_TURTLESIM_PROFILE')
        if prof_path:
            import cProfile
            prof = cProfile.Profile()
            prof.enable()
        try:
            if self.sim_time:
                self._loop_sim()
            else:
                self._loop_wall()
        except Exception as e:
            if self.stop.is_set() or rospy.is_shutdown():
                return          # publishers close under us at shutdown
            rospy.logfatal('turtlesim step loop failed: %r' % e)
            rospy.signal_shutdown('step loop failed')
        finally:
            self._drain()       # nobody waits forever on a request the loop will not run
            if prof_path:
                prof.disable()
                prof.dump_stats(prof_path)

    def _loop_wall(self):
        # Like turtlesim's QTimer: 16 ms ticks on the wall clock, no catching up when late,
        # and a first tick that only starts the clock.
        next_t = time.monotonic()
        first = True
        while not self.stop.is_set():
            next_t += DT
            delay = next_t - time.monotonic()
            if delay > 0:
                self.stop.wait(delay)
            elif delay < -DT:
                next_t = time.monotonic()
            if first:
                first = False
                continue
            self.tick(time.monotonic())

    def _loop_sim(self):
        period = DT / self.factor if self.factor > 0 else 0.0
        t0, k0 = time.monotonic(), 0
        clock = self.clock_msg
        pacer, set_time = self.pacer, self.internals.set_time
        while not self.stop.is_set():
            if pacer is not None and not pacer.may_step(self.step_count):
                for t, why in pacer.wait(self.step_count, self._commanded_by_anyone, self.stop, self._drain,
                                         lambda: self.clock_pub.publish(clock)):
                    rospy.loginfo('pacing: %s for %s: stepping on without waiting for it until its next '
                                  'command' % ('no cmd_vel for %g s of wall time' % pacer.timeout
                                               if why == 'timeout' else 'nothing publishes cmd_vel any more',
                                               t.name))
                if self.stop.is_set():
                    break
            self.step_count += 1
            ns = self.step_count * 16000000          # integer nanoseconds: no drift over hours
            self.sim_now = ns * 1e-9
            clock.clock = rospy.Time(ns // 1000000000, ns % 1000000000)
            set_time(clock.clock)                    # our own time, without the /clock loopback
            self.clock_pub.publish(clock)
            self.tick(self.sim_now)
            if period:
                delay = t0 + (self.step_count - k0) * period - time.monotonic()
                if delay > 0:
                    self.stop.wait(delay)
                elif delay < -0.5:                  # far behind (a stall): start pacing afresh
                    t0, k0 = time.monotonic(), self.step_count

    @staticmethod
    def _commanded_by_anyone(turtle):
        return turtle.alive and turtle.cmd_sub.get_num_connections() > 0

    # -- life cycle ----------------------------------------------------------------------------
    def start(self):
        self._drain()
        self.clear()
        self.spawn_initial()
        self.thread.start()

    def shutdown(self):
        """Stop the step thread (called from rospy's shutdown hook)."""
        self.stop.set()
        if self.pacer is not None:
            self.pacer.wake()
        if self.thread.is_alive() and self.thread is not threading.current_thread():
            self.thread.join(3.0)


def read_initial():
    """The (name, x, y, theta) turtles asked for by ~spawn and ~random_spawn, or [] for turtle1."""
    out = []
    spawn = rospy.get_param('~spawn', [])
    if not isinstance(spawn, list):
        raise ConfigError('~spawn must be a list of {name, x, y, theta}, got %r' % (spawn,))
    for k, s in enumerate(spawn):
        if not isinstance(s, dict) or 'x' not in s or 'y' not in s:
            raise ConfigError('~spawn[%d] must be a map with x and y (name, theta optional): %r' % (k, s))
        name, x, y, theta = str(s.get('name', '')), s['x'], s['y'], s.get('theta', 0.0)
        if not valid(x, y, theta) or isinstance(x, bool):
            raise ConfigError('~spawn[%d] has a non-numeric, non-finite or absurd pose: %r' % (k, s))
        if name and name_error(name):
            raise ConfigError('~spawn[%d]: %s' % (k, name_error(name)))
        out.append((name, float(x), float(y), float(theta)))
    rs = rospy.get_param('~random_spawn', None)
    if rs is not None:
        if not isinstance(rs, dict):
            raise ConfigError('~random_spawn must be a map {count, seed}, got %r' % (rs,))
        count, seed = rs.get('count', 0), rs.get('seed', 0)
        if not isinstance(count, int) or isinstance(count, bool) or count < 0:
            raise ConfigError('~random_spawn/count must be a non-negative integer, got %r' % (count,))
        rng = random.Random(seed)
        for k in range(count):
            x = rng.uniform(SPAWN_MARGIN, WORLD - SPAWN_MARGIN)
            y = rng.uniform(SPAWN_MARGIN, WORLD - SPAWN_MARGIN)
            theta = rng.uniform(-math.pi, math.pi)
            out.append(('turtle%d' % k, x, y, theta))
    names = [n for n, _, _, _ in out if n]
    if len(names) != len(set(names)):
        raise ConfigError('~spawn and ~random_spawn give the same name twice: %s' % names)
    return out


def main():
    """Run the headless turtlesim node (name `turtlesim`).

    Private parameters:
      ~background_r, ~background_g, ~background_b (int, 69, 86, 255): canvas colour, set when
          absent, read at start-up and on clear and reset.
      ~real_time_factor (float, 1.0): with /use_sim_time true, how many times faster than wall
          time the simulator steps and publishes /clock; 0 = as fast as it can.
      ~spawn (list of {name, x, y, theta}, none): turtles to start with instead of turtle1.
      ~random_spawn ({count, seed}, none): count turtles turtle0.. at seeded random positions
          at least 1 m from the walls, instead of (or after those of ~spawn) turtle1.
      ~snapshot_path (str, $ROS_HOME/turtlesim.png): where ~snapshot writes the PNG.
      ~snapshot_on_exit (bool, false): write the snapshot at shutdown too.
      ~pace (float s, 0 = off): with /use_sim_time true, never step more than this (rounded up
          to whole 16 ms steps) past the latest cmd_vel of any turtle that is being driven; set
          it to the drivers' control period (formation.launch: 0.05, the controllers' 20 Hz).
      ~pace_timeout (float, wall s, 1.0): stop waiting for a turtle whose commands have not come
          for this long (a paused or dead driver) until its next command.
      ~rospy_internals (bool, true): use the rospy 1.15 internals of
          headless_turtlesim.rospy_internals for speed; false (or another rospy) uses public API.
    """
    rospy.init_node('turtlesim')
    for c, v in zip('rgb', DEFAULT_BACKGROUND):
        if not rospy.has_param('~background_' + c):
            rospy.set_param('~background_' + c, v)
    try:
        sim_time = bool(rospy.get_param('/use_sim_time', False))
        factor = rospy.get_param('~real_time_factor', 1.0)
        if isinstance(factor, bool) or not valid(factor) or float(factor) < 0:
            raise ConfigError('~real_time_factor must be a finite number >= 0, got %r' % (factor,))
        initial = read_initial()
        pace = rospy.get_param('~pace', 0.0)
        if isinstance(pace, bool) or not valid(pace) or float(pace) < 0:
            raise ConfigError('~pace must be a finite number of seconds >= 0 (0: off), got %r' % (pace,))
        pace_timeout = rospy.get_param('~pace_timeout', 1.0)
        if isinstance(pace_timeout, bool) or not valid(pace_timeout) or float(pace_timeout) <= 0:
            raise ConfigError('~pace_timeout must be a finite number of seconds > 0, got %r' % (pace_timeout,))
        use_internals = rospy.get_param('~rospy_internals', True)
        if not isinstance(use_internals, bool):
            raise ConfigError('~rospy_internals must be true or false, got %r' % (use_internals,))
    except ConfigError as e:
        rospy.logfatal(str(e))
        raise SystemExit(1)
    path = os.path.expanduser(str(rospy.get_param(
        '~snapshot_path', os.path.join(rospkg.get_ros_home(), 'turtlesim.png'))))
    on_exit = bool(rospy.get_param('~snapshot_on_exit', False))

    internals = Internals(use_internals)
    if sim_time:
        # rospy subscribed this node to /clock; it is the one publishing it, so the simulator
        # sets rospy's time directly each step: one connection and deserialisation less per step.
        internals.own_clock()
    sim = Simulator(sim_time, float(factor), path, initial, float(pace), float(pace_timeout), internals)
    rospy.loginfo('Starting turtlesim with node name %s (%s)' % (rospy.get_name(), internals.describe()))
    if sim_time:
        rospy.loginfo('Simulated time: publishing /clock, %s%s' % (
            'as fast as possible' if factor == 0 else '%gx real time' % factor,
            ', paced to within %d steps of every driven turtle\'s last cmd_vel' % sim.pacer.lead
            if sim.pacer else ''))
    else:
        for name in ('~real_time_factor', '~pace'):
            if rospy.has_param(name):
                rospy.logwarn('%s is ignored: /use_sim_time is not true, so turtlesim runs on wall '
                              'time at 1x' % name)
    rospy.Service('spawn', Spawn, sim.on_spawn)
    rospy.Service('kill', Kill, sim.on_kill)
    rospy.Service('clear', Empty, sim.on_clear)
    rospy.Service('reset', Empty, sim.on_reset)
    rospy.Service('~snapshot', Trigger, sim.on_snapshot)

    def on_shutdown():
        sim.shutdown()
        if on_exit:
            try:
                png.write(path, sim.picture())
                rospy.loginfo('Wrote snapshot %s' % path)
            except OSError as e:
                rospy.logerr('Could not write snapshot %s: %s' % (path, e))
    rospy.on_shutdown(on_shutdown)
    sim.start()
    rospy.spin()
