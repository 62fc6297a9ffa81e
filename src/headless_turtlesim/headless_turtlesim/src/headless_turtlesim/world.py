"""turtlesim's world: the turtles, the canvas, spawn/kill/clear/reset and the tick (step thread)."""
import time

import rospy

from headless_turtlesim import bases
from headless_turtlesim.kinematics import CENTER, WALL_WARNING, Swarm
from headless_turtlesim.names import name_error
from headless_turtlesim.pacing import STEP_NS
from headless_turtlesim.raster import DEFAULT_BACKGROUND, Canvas
from headless_turtlesim.rospy_internals import Internals
from headless_turtlesim.turtle import Turtle


class World:
    """turtlesim's frame: the turtles, the canvas, the step count and the tick.

    Its operations run on the step thread (rospy callbacks reach them through ``handoff``); the
    step loop (step_loop.StepLoop) advances ``step_count`` and ``sim_now`` under sim time.
    """

    def __init__(self, sim_time, real_time_factor, initial, handoff, pacer=None, internals=None,
                 team=None, base=None, noise_seed=0):
        self.sim_time = sim_time
        # bases.resolve()'s figures, or None (ideal): which models each new turtle gets
        self.base_fig = base if base is not None and not bases.base_is_ideal(base) else None
        self.pose_fig = base if base is not None and not bases.pose_is_ideal(base) else None
        self.noise_seed = noise_seed
        self.models = self.base_fig is not None or self.pose_fig is not None
        self.team = team             # a team_poses.TeamPosesPublisher, or None
        self.internals = internals or Internals()
        self.pacer = pacer
        self.pipeline = None         # a pacing.Pipeline (~pipelined), or None
        self.handoff = handoff
        self.initial = initial
        self.swarm = Swarm()
        self.canvas = Canvas()
        self.turtles = []            # index i matches the swarm's index i
        self.id_counter = 0
        self.step_count = 0
        self.sim_now = 0.0
        # Under sim time a throttled copy of the wall warning is enough; at real time it is per tick.
        self.warn_period = 1.0 if sim_time and real_time_factor != 1.0 else 0.0

    # -- time --------------------------------------------------------------------------------
    def now(self):
        """The clock the command timeout counts: simulated seconds, or wall time as turtlesim."""
        return self.sim_now if self.sim_time else time.monotonic()

    def step_stamp(self):
        """The simulated time of this step, exact (from the step count in integer nanoseconds: a
        float's 2.4639999 s would name the step before to whoever counts steps from it)."""
        ns = self.step_count * STEP_NS
        return rospy.Time(ns // 1000000000, ns % 1000000000)

    def take_due(self):
        """Pipelined commands whose step has come take effect (step thread, before each step)."""
        for t, (vx, vy, w) in self.pipeline.due(self.step_count):
            if t.alive:
                t.cmd = (vx, vy, w, self.now())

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
        t = Turtle(self, name)
        if self.base_fig is not None:
            t.base = bases.BaseModel(self.base_fig)
        if self.pose_fig is not None:
            t.stream = bases.PoseStream(self.pose_fig, self.noise_seed, name)
        self.turtles.append(t)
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
                if self.pipeline is not None:
                    self.pipeline.forget(t)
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

    def reset(self):
        """turtlesim's reset(): kill every turtle, restart the name counter, turtle1 at the centre, clear."""
        for t in list(self.turtles):
            self.kill_turtle(t.name)
        self.id_counter = 0
        self.spawn_turtle('', CENTER, CENTER, 0.0)
        self.clear()

    def spawn_initial(self):
        """The start-up turtles: ~spawn and ~random_spawn if given, else turtle1 at the centre."""
        for name, x, y, theta in self.initial or [('', CENTER, CENTER, 0.0)]:
            if not self.spawn_turtle(name, x, y, theta):
                rospy.logerr('A turtled named [%s] already exists' % name)

    def picture(self):
        """The canvas with every turtle drawn on it (an RGB array)."""
        sw = self.swarm
        return self.canvas.with_turtles(zip(sw.x.tolist(), sw.yq.tolist(), sw.theta.tolist()))

    def _localized(self, poses):
        """What each turtle's pose stream gives at this step (None: no pose this step), the
        latest pose each has given (its true pose before the first) for team_poses, and how many
        steps old each of those is (0: taken this step)."""
        out, latest, ages = [], [], []
        for t, p in zip(self.turtles, poses):
            if t.stream is None:
                out.append(p)
                latest.append(p)
                ages.append(0)
            else:
                out.append(t.stream.step(self.step_count, p))
                if t.stream.last is None:
                    latest.append(p)
                    ages.append(0)
                else:
                    latest.append(t.stream.last)
                    ages.append(self.step_count - t.stream.last_sampled)
        return out, latest, ages

    # -- the tick ------------------------------------------------------------------------------
    def tick(self, now, publish=True):
        """One turtlesim update: inputs, teleports, timeout, integration, clamping, publishing, pens.
        ``publish`` False (a step between two of ``~publish_period``): the poses and colours of
        the step are not published; each turtle's next published pose is its latest then."""
        self.handoff.drain()
        sw, canvas, turtles = self.swarm, self.canvas, self.turtles
        for i, t in enumerate(turtles):
            cmd = t.cmd
            if cmd is not t.applied:
                t.applied = cmd
                if t.base is None:
                    sw.command(i, *cmd)
                elif cmd is not None:
                    t.base.command(cmd[0], cmd[1], cmd[2], self.step_count)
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
            if t.base is not None:
                # the base's own latency, limits and timeout; turtlesim's timeout stays away
                sw.vx[i], sw.vy[i], sw.w[i] = t.base.step(self.step_count, now)
                sw.last_cmd[i] = now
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
        poses = team_poses = sw.poses()
        ages = None
        if self.models:
            poses, team_poses, ages = self._localized(poses)
        if self.team is not None:
            # each pose stamped when it was taken: a late localization's poses are that old
            self.team.step(now, self.step_stamp() if self.sim_time else rospy.Time.now(),
                           [t.name for t in turtles], team_poses, ages=ages)
        for i, (t, p) in enumerate(zip(turtles, poses)):
            if p is not None:
                t.pending = p
            if publish:
                p, t.pending = t.pending, None
                if p is not None and subscribed(t.pose_pub):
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
