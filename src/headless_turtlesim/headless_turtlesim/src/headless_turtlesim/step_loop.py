"""The step thread: ticks the world on the wall clock as turtlesim, or owns simulated time (/clock, pacing)."""
import os
import threading
import time

import rospy
from rosgraph_msgs.msg import Clock

from headless_turtlesim.kinematics import DT
from headless_turtlesim.pacing import publish_due, publish_every_ns


class StepLoop:
    """The thread that ticks a World: 16 ms wall-clock ticks, or sim-time steps paced to a factor."""

    def __init__(self, world, real_time_factor, stop, publish_period=0.0, undriven_factor=0.0):
        self.world = world
        self.factor = real_time_factor
        # with pacing: no faster than this while a turtle is not driven (0: no such limit)
        self.undriven_factor = undriven_factor
        self.every_ns = publish_every_ns(publish_period)   # 0: /clock and poses every step
        self.stop = stop             # set by shutdown(); the world's handoff gives up on it too
        self.clock_pub = None
        if world.sim_time:
            # Synchronous on purpose: a queued publisher hands every /clock message to a writer
            # thread per subscriber and yields the GIL (time.sleep(0)) each time, which halved the
            # step rate. The price: a subscriber that stops reading without disconnecting stalls
            # the simulation once its socket buffer is full (sim time then waits for it).
            self.clock_pub = world.internals.unqueued_publisher('/clock', Clock)
        self.clock_msg = Clock()
        self.waited = 0.0            # wall s the paced loop spent waiting for its drivers
        self.waits = 0
        self.started = None
        self.thread = threading.Thread(target=self._loop, name='turtlesim_step', daemon=True)

    def _loop(self):
        # Developer aid (bench/sim_rtf.py --profile): cProfile only sees the thread it runs in.
        prof_path = os.environ.get('HEADLESS_TURTLESIM_PROFILE')
        if prof_path:
            import cProfile
            prof = cProfile.Profile()
            prof.enable()
        try:
            if self.world.sim_time:
                self._loop_sim()
            else:
                self._loop_wall()
        except Exception as e:
            if self.stop.is_set() or rospy.is_shutdown():
                return          # publishers close under us at shutdown
            rospy.logfatal('turtlesim step loop failed: %r' % e)
            rospy.signal_shutdown('step loop failed')
        finally:
            self.world.handoff.drain()   # nobody waits forever on a request the loop will not run
            if prof_path:
                prof.disable()
                prof.dump_stats(prof_path)

    def _loop_wall(self):
        # Like turtlesim's QTimer: 16 ms ticks on the wall clock, no catching up when late,
        # and a first tick that only starts the clock.
        world = self.world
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
            world.tick(time.monotonic())

    def _loop_sim(self):
        world = self.world
        asked = DT / self.factor if self.factor > 0 else 0.0
        undriven = DT / self.undriven_factor if self.undriven_factor > 0 else 0.0
        period = asked
        t0, k0 = time.monotonic(), 0
        clock = self.clock_msg       # the last /clock published (what a stalled wait publishes again)
        pacer, set_time, every_ns = world.pacer, world.internals.set_time, self.every_ns
        while not self.stop.is_set():
            if pacer is not None and not pacer.may_step(world.step_count):
                w0 = time.monotonic()
                for t, why in pacer.wait(world.step_count, self._commanded_by_anyone, self.stop,
                                         world.handoff.drain, lambda: self.clock_pub.publish(clock)):
                    rospy.loginfo('pacing: %s for %s: stepping on without waiting for it until its next '
                                  'command' % ('no cmd_vel for %g s of wall time' % pacer.timeout
                                               if why == 'timeout' else 'nothing publishes cmd_vel any more',
                                               t.name))
                self.waited += time.monotonic() - w0
                self.waits += 1
                if self.stop.is_set():
                    break
            if world.pipeline is not None:
                world.take_due()                     # before the step they act in
            world.step_count += 1
            now = world.step_stamp()                 # integer nanoseconds: no drift over hours
            world.sim_now = now.to_nsec() * 1e-9
            set_time(now)                            # our own time, without the /clock loopback
            due = publish_due(world.step_count, every_ns)
            if due:
                clock.clock = now
                self.clock_pub.publish(clock)
            world.tick(world.sim_now, publish=due)
            if undriven > asked:
                # a turtle that has had no command yet (a team still being spawned): nothing
                # paces the simulator for it, so the wall clock does (pacer.ever: the turtles
                # that have had one, a subset of world.turtles)
                slow = undriven if len(pacer.ever) < len(world.turtles) else asked
                if slow != period:
                    period, t0, k0 = slow, time.monotonic(), world.step_count
            if period:
                delay = t0 + (world.step_count - k0) * period - time.monotonic()
                if delay > 0:
                    self.stop.wait(delay)
                elif delay < -0.5:                  # far behind (a stall): start pacing afresh
                    t0, k0 = time.monotonic(), world.step_count

    @staticmethod
    def _commanded_by_anyone(turtle):
        return turtle.alive and turtle.cmd_sub.get_num_connections() > 0

    # -- life cycle ----------------------------------------------------------------------------
    def start(self):
        """Set the world up as turtlesim starts (queued requests, the canvas, the first turtles), then tick."""
        self.world.handoff.drain()
        self.world.clear()
        self.world.spawn_initial()
        self.started = time.monotonic()
        self.thread.start()

    def pacing_summary(self):
        """One line on how the paced loop spent its wall time (for the log at shutdown)."""
        pacer, world = self.world.pacer, self.world
        wall = time.monotonic() - (self.started or time.monotonic())
        return ('pacing: %d steps (%.1f s simulated) in %.1f s wall; waited for the drivers %d times, '
                '%.1f s in all; %d steps let through after a %g s wait'
                % (world.step_count, world.sim_now, wall, self.waits, self.waited, pacer.crept, pacer.creep))

    def shutdown(self):
        """Stop the step thread (called from rospy's shutdown hook)."""
        self.stop.set()
        if self.world.pacer is not None:
            self.world.pacer.wake()
        if self.thread.is_alive() and self.thread is not threading.current_thread():
            self.thread.join(3.0)
