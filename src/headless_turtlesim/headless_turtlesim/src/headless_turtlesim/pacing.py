"""Keeping simulated time within one control period of the controllers (ROS-free).

Under sim time at ``~real_time_factor`` 0 the simulator steps as fast as it can, and on a busy
machine it runs ahead of the nodes that drive it: their commands then act late in simulated
time, and the same launch gives other trajectories at other speeds. With pacing on, a turtle
that receives commands is *driven*: the simulator does not take a step past ``lead`` steps
beyond the step at which that turtle's latest command arrived. A controller on a ROS-time
``Rate`` of period ``pace`` wakes at most ``pace`` after its previous command (its next tick is
its previous one plus the period, and that tick came at or before the command's arrival), so
``lead = ceil(pace / dt)`` steps always reach that wake-up and never stall a controller that
keeps its rate; the commands then act at most ``lead`` steps late whatever the speed.

A controller can also wake later than that: rospy's ``Rate.sleep`` reads the time twice (once
for what is left of the period, once more as the start of the sleep), so when the simulator
steps between the two reads the next tick slips by those steps, possibly past the limit. The
simulator then waits for a command that comes only after a step it will not take. So a wait
that lasts ``creep`` wall seconds (0.25) lets one step through and waits again: a driver that
overslept is reached a step at a time, and a late one (a loaded machine) is run ahead of by at
most one step per ``creep``. The workspace's drivers tick without that slip
(formation_common.tick.TickRate), so for them ``creep`` only bounds a stall; 20 ms (it was)
let the simulator run ahead of drivers that a loaded machine made 20 ms late, which changed the
results (the package README has the figures).

A driven turtle stops being waited for (until its next command) when nothing publishes to its
command topic any more (``connected`` says so: a controller that died or was killed), or when
the simulator has waited ``timeout`` wall seconds for it (a paused or frozen controller, a
person who drove it once): a dead node cannot stall the simulation.
"""
import math
import threading
import time


def lead_steps(pace, dt):
    """Steps a command keeps the simulator going: the smallest whole number of steps >= pace."""
    return max(1, int(math.ceil(pace / dt - 1e-9)))


class Pacer:
    """Which steps the simulator may take: one ``limit`` step per driven turtle.

    ``commanded(key, step)`` is called from the command callbacks (any thread); ``floor`` (the
    smallest limit, read without a lock) lets the step thread take the fast path, and ``wait``
    blocks it until every driven turtle allows the next step.
    """

    def __init__(self, pace, dt, timeout, creep=0.25, clock=time.monotonic):
        self.lead = lead_steps(pace, dt)
        self.timeout = float(timeout)
        self.creep = creep                       # wall s before one step is let through (None: never)
        self.crept = 0                           # steps let through so, for diagnostics
        self.clock = clock
        self.cond = threading.Condition()        # re-entrant: ``work`` may call forget()
        self.limits = {}                         # key -> last step it allows
        self.blocked = {}                        # key -> (limit it blocked at, wall time it started)
        self.floor = math.inf                    # <= every limit: below it no wait is needed
        self.ever = set()                        # every key that has had a command (until forgotten)

    def commanded(self, key, step):
        """A command for ``key`` arrived while the simulator was at ``step``."""
        self.commanded_until(key, step + self.lead)

    def commanded_until(self, key, limit):
        """A command for ``key`` allows every step up to ``limit`` (a pipelined one: Pipeline)."""
        with self.cond:
            self.ever.add(key)
            self.limits[key] = limit
            if limit < self.floor:
                self.floor = limit
            self.cond.notify()

    def forget(self, key):
        """``key`` is gone (a killed turtle)."""
        with self.cond:
            self.limits.pop(key, None)
            self.blocked.pop(key, None)
            self.ever.discard(key)
            self.cond.notify()

    def wake(self):
        """Have a waiting ``wait`` look again (new work, or a stop)."""
        with self.cond:
            self.cond.notify()

    def driven(self):
        """The keys waited for now."""
        with self.cond:
            return list(self.limits)

    def may_step(self, step):
        """True if every driven turtle surely allows the step after ``step`` (the lock-free
        fast test; False means: ask ``blockers`` or ``wait``)."""
        return step < self.floor

    def blockers(self, step):
        """The driven turtles that do not allow the step after ``step`` (refreshes ``floor``)."""
        with self.cond:
            out = [k for k, lim in self.limits.items() if lim <= step]
            if not out:
                self.floor = min(self.limits.values(), default=math.inf)
            return out

    def wait(self, step, connected, stop, work=None, nudge=None, poll=0.02):
        """Block until every driven turtle allows the step after ``step``, ``stop`` (an Event)
        is set, the turtles that block it are released (disconnected, or ``timeout``), or it has
        waited ``creep`` (one step is then let through).

        ``connected(key)`` says whether anything still publishes ``key``'s commands; ``work()``
        (the simulator's pending service requests) runs whenever the wait wakes; ``nudge()``
        runs every ``poll`` wall seconds of waiting (the simulator publishes /clock again: rospy's
        sleep checks the time outside the lock it waits on, so a /clock that comes just between
        the check and the wait is missed, and that sleeper then waits 0.5 s wall for the next
        one; a simulator that waits for that very sleeper would send none). Returns the list of
        (key, why) released, why being 'disconnected' or 'timeout'."""
        released = []
        start = last_nudge = self.clock()
        with self.cond:
            while not stop.is_set():
                if work is not None:
                    work()
                now = self.clock()
                if nudge is not None and now - last_nudge >= poll:
                    last_nudge = now
                    nudge()
                blockers = self.blockers(step)
                if not blockers:
                    for k in list(self.blocked):
                        if k not in self.limits or self.limits[k] != self.blocked[k][0]:
                            del self.blocked[k]
                    return released
                wait_for = poll
                for k in blockers:
                    lim = self.limits[k]
                    since = self.blocked.get(k)
                    if since is None or since[0] != lim:
                        since = self.blocked[k] = (lim, now)
                    why = None
                    if not connected(k):
                        why = 'disconnected'
                    elif now - since[1] >= self.timeout:
                        why = 'timeout'
                    if why:
                        del self.limits[k]
                        del self.blocked[k]
                        released.append((k, why))
                    else:
                        wait_for = min(wait_for, since[1] + self.timeout - now)
                if any(k in self.limits for k in blockers):
                    if self.creep is not None:
                        if now - start >= self.creep:
                            self.crept += 1
                            return released
                        wait_for = min(wait_for, start + self.creep - now)
                    self.cond.wait(max(wait_for, 0.0))
        return released


STEP_NS = 16000000          # one step in integer nanoseconds (kinematics.DT)


class Pipeline:
    """Commands that take effect a fixed number of steps after the tick they answer
    (``~pipelined``: robot_nodes' formation_msgs/TeamCommands, stamped with the /team_poses they
    were computed from).

    Without it a paced simulator applies a command at the step it arrives, and waits for it at
    most ``lead`` steps after the previous one: each control period is a round trip (the poses
    out, the drivers' round, the commands back) while one side waits for the other, and a command
    that arrives one step earlier or later acts one step earlier or later. Pipelined, the commands
    of the tick at step P take effect at step ``P + delay`` (``delay`` = ``lead``: the next tick's
    step, or the one after it), whenever they arrive, and they allow the simulator up to step
    ``P + delay + gap`` (``gap``: the fewest steps between two ticks, ``floor(pace / dt)``). The
    next tick comes at least ``gap`` steps after P, so the simulator never passes a tick's
    effect step before its commands are in (it waits there); and a tick at most ``delay`` steps
    after P is always reached, so it never waits for commands of a tick it has not shown. So
    every command acts at the same step whatever the speed and the load (a real robot's
    commands act a sensing delay after its poses, too), and while the drivers compute a
    period's commands the simulator steps that period: the two sides overlap.

    ``add`` from the command callbacks (any thread), ``due`` from the step thread.
    """

    def __init__(self, pace, dt):
        self.delay = lead_steps(pace, dt)
        self.gap = max(1, int(math.floor(pace / dt + 1e-9)))
        self.lock = threading.Lock()
        self.pending = []               # (effect step, arrival order, key, command), in arrival order
        self.count = 0
        self.late = 0                   # commands that came after their effect step (a stall)

    @staticmethod
    def tick_step(stamp_ns, step_ns=STEP_NS):
        """The step of a tick stamped ``stamp_ns``: the first step at or after it, within a
        microsecond (a stamp made from a float is a nanosecond off either way); None for a zero
        stamp (a client that does not stamp its ticks: its commands act when they come)."""
        if stamp_ns <= 0:
            return None
        return -(-(int(stamp_ns) - 1000) // step_ns)

    def add(self, key, command, tick, step):
        """``command`` for ``key`` answers the tick at step ``tick``; the simulator is at
        ``step``. Returns the last step it allows (for Pacer.commanded_until)."""
        effect = tick + self.delay
        with self.lock:
            self.count += 1
            if effect < step:
                self.late += 1
            self.pending.append((effect, self.count, key, command))
        return effect + self.gap

    def due(self, step):
        """[(key, command)] of every command whose effect step is ``step`` or earlier, in the
        order they came (a later one for the same key overrides an earlier one)."""
        with self.lock:
            if not self.pending or min(p[0] for p in self.pending) > step:
                return []
            now = [p for p in self.pending if p[0] <= step]
            self.pending = [p for p in self.pending if p[0] > step]
        now.sort()
        return [(key, cmd) for _, _, key, cmd in now]

    def forget(self, key):
        """``key`` is gone (a killed turtle): its pending commands are dropped."""
        with self.lock:
            self.pending = [p for p in self.pending if p[2] is not key]


def publish_every_ns(period):
    """``~publish_period`` (simulated s; 0: every step) as whole nanoseconds for ``publish_due``."""
    return int(round(float(period) * 1e9))


def publish_due(step, every_ns, step_ns=STEP_NS):
    """True if ``step`` publishes /clock and the poses: every step when ``every_ns`` is 0, else
    the first step at or after each multiple of ``every_ns`` simulated ns.

    Integer arithmetic, so that step 10**7 (44 hours) is as exact as step 1. A driver whose
    period is a multiple of ``every_ns`` (formation.launch: 50 ms for the 20 Hz controllers and
    filters, the 10 Hz formation node) sees its ticks at the very steps it sees with a /clock
    every step (the first step at or after each multiple of its period), and the same poses, for
    a third of the messages; the pacer's lead still reaches every such tick (a command at a
    published step P allows P + ceil(period / dt), and the next multiple's first step is no later).
    """
    if every_ns <= 0 or step <= 1:
        return True
    return (step * step_ns) // every_ns != ((step - 1) * step_ns) // every_ns
