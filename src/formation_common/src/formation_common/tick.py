"""The tick of every driver in ROS time (controllers, formation nodes, filters, scenario):
rospy.Rate without its two slips under simulated time, and the loop that ticks nodes on it."""
import time

import rospy


class TickRate(object):
    """``rospy.Rate`` for a controller under simulated time, without its two slips.

    rospy's Rate.sleep reads the time once for what is left of the period and once more as the
    start of the sleep, so a /clock that comes between the two moves the tick later; and
    rospy.sleep tests the time outside the lock it then waits on, so a /clock that comes just
    between is missed and the sleeper waits 0.5 s wall for the next one. A simulator that keeps
    pace with its drivers (headless_turtlesim ``~pace``) waits for exactly this tick, so each
    slip stalls it. Here the ticks are fixed multiples of the period (the next is the last plus
    the period, as ros::Rate's), and the time is tested under rospy's time condition, which
    /clock notifies after it sets the time. On wall time it is rospy.Rate. Raises what
    Rate.sleep raises (ROSInterruptException at shutdown, ROSTimeMovedBackwardsException).

    Under simulated time the ticks are whole multiples of the period of ROS time (0.05, 0.10,
    ... s at 20 Hz), whenever the node started: every driver of a rate ticks at the same steps,
    a restarted one too, and a simulator that publishes /clock only once per control period
    (headless_turtlesim ``~publish_period``) publishes at each of those ticks.
    """

    def __init__(self, hz):
        self.period = rospy.Duration.from_sec(1.0 / hz)
        self.wall = rospy.rostime.is_wallclock()
        self.rate = rospy.Rate(hz) if self.wall else None
        self.last = self._aligned(rospy.rostime.get_rostime())

    def _aligned(self, t):
        """The last multiple of the period at or before ``t`` (wall time: ``t``)."""
        if self.wall:
            return t
        p = self.period.to_nsec()
        ns = t.to_nsec() // p * p
        return rospy.Time(ns // 1000000000, ns % 1000000000)

    def sleep(self):
        if self.wall:
            return self.rate.sleep()
        cond = rospy.rostime.get_rostime_cond()
        target = self.last + self.period
        start = rospy.rostime.get_rostime()
        with cond:
            while True:
                if rospy.core.is_shutdown():
                    raise rospy.ROSInterruptException('ROS shutdown request')
                now = rospy.rostime.get_rostime()
                if now < start:
                    self.last = now
                    raise rospy.ROSTimeMovedBackwardsException((start - now).to_sec())
                if now >= target:
                    break
                cond.wait(0.5)
        # a tick more than two periods late (a stall, a paused simulator) starts afresh
        self.last = self._aligned(now) if now - target > self.period * 2 else target


def tick_round(nodes, around=None, stamp=None):
    """One round: tick() of every one of ``nodes``; ``around`` (robot_nodes' CommandBatch): its
    begin(stamp) before and end() after, in this thread. ``stamp`` (rospy.Time): the tick's
    time, which the round's TeamCommands carries (None: the time it is sent)."""
    if around is not None:
        around.begin(stamp)
    try:
        for node in nodes:
            node.tick()
    finally:
        if around is not None:
            around.end()


def run_ticks(nodes, rate_hz, around=None):
    """Call tick() of every one of ``nodes`` at ``rate_hz`` (ROS time) until shutdown; a jump
    of ROS time backwards drops what each had stored. ``around``: as tick_round's."""
    rate = TickRate(rate_hz)
    while not rospy.is_shutdown():
        tick_round(nodes, around, None if rate.wall else rate.last)
        try:
            rate.sleep()
        except rospy.ROSTimeMovedBackwardsException:
            for node in nodes:
                node.time_jumped()
        except rospy.ROSInterruptException:
            break


def loop_publisher(topic, data_class, wall_queue=1):
    """A publisher of the paced loop's messages (commands, robot poses, goals).

    Under simulated time a synchronous one (``queue_size=None``): the message is written to
    every subscriber's socket in the publishing thread, as the simulator writes its poses, with
    no writer thread per connection to wake (a rospy hop: 86-94 us so, 144-164 us through the
    queue; doc/pacing.md), and a simulator that keeps pace with its drivers waits for it anyway.
    On wall time (a robot) rospy's queue of ``wall_queue`` (1): a slow link must not block the
    control loop, and the newest message is the one that matters.
    """
    if rospy.rostime.is_wallclock():
        return rospy.Publisher(topic, data_class, queue_size=wall_queue)
    import warnings
    with warnings.catch_warnings():          # rospy warns about queue_size=None on purpose
        warnings.simplefilter('ignore', SyntaxWarning)
        return rospy.Publisher(topic, data_class, queue_size=None)


def publish_except(pub, msg, skip):
    """Publish ``msg`` on ``pub`` to every subscriber but the nodes named in ``skip`` (a node name,
    or a set of them): a batch's reader that has the message in the batch already (robot_nodes'
    /team_cmd_vel for the simulator, the formation node's /team_goals for robot_nodes).

    Uses rospy 1.15's publisher internals (``pub.impl.connections``, each with the subscriber's
    node name as ``endpoint_id``, and ``impl.publish(msg, connection_override)``, what rospy uses
    to send a latched message to one new subscriber); with a rospy that has them not, it
    publishes to all, and the reader then gets the message twice: correct, only slower. With no
    other subscriber nothing is serialised."""
    skip = {skip} if isinstance(skip, str) else set(skip)
    impl = getattr(pub, 'impl', None)
    conns = getattr(impl, 'connections', None)
    if conns is None or not hasattr(impl, 'publish'):
        pub.publish(msg)
        return
    others = [c for c in conns if getattr(c, 'endpoint_id', None) not in skip]
    if not others:
        return
    impl.acquire()
    try:
        for c in others:
            impl.publish(msg, connection_override=c)
    finally:
        impl.release()


def wait_for_time(stamp, timeout):
    """Wait until ROS time is at least ``stamp`` (rospy.Time), ``timeout`` wall s at most (under
    rospy's time condition, which /clock notifies); True if it came."""
    cond = rospy.rostime.get_rostime_cond()
    deadline = time.monotonic() + timeout
    with cond:
        while rospy.rostime.get_rostime() < stamp:
            left = deadline - time.monotonic()
            if left <= 0 or rospy.core.is_shutdown():
                return False
            cond.wait(min(left, 0.05))
    return True


class EventTicks(object):
    """Ticks ``nodes`` on the message that completes each period, instead of on a timer.

    For a process whose inputs all come in one message a period (robot_nodes fed from
    /team_poses, the simulator's every pose of one step): ``on_message(stamp)`` with each
    message's stamp, in the thread that took it in, ticks one round when the stamp reaches the
    next whole multiple of the period (the step a TickRate would tick at: a message at every
    step or once a period ticks at the same steps). The round then always sees that message's
    poses: a timer thread woken by /clock ran before or after the thread that read the step's
    poses, as the two threads happened to run (doc/pacing.md, section 12). A stamp that goes
    back (a reset, a restarted simulator) drops what each node had stored, as a jump of ROS time
    backwards does for run_ticks. Ticks come no more often than the messages: a stream slower
    than the rate gets a throttled warning from the caller (``take_slower()``: True once three
    gaps in a row between two stamps were longer than 1.5 periods, since it was last taken).
    """

    def __init__(self, nodes, rate_hz, around=None, prepare=None):
        self.nodes, self.around = nodes, around
        # a callable(stamp) run before each round, in this thread (robot_nodes' GoalLock: the
        # goals the round takes)
        self.prepare = prepare
        self.stamp = None     # rospy.Time of the round being ticked (None between rounds)
        self.period_ns = int(round(1e9 / rate_hz))
        self.next_ns = None
        self.last_ns = None
        self.slower = False
        self.gaps = 0         # gaps of more than 1.5 periods in a row

    def take_slower(self):
        """True if the stream was found slower than the rate since the last call (then cleared)."""
        slower, self.slower = self.slower, False
        return slower

    def on_message(self, stamp):
        """Tick a round if ``stamp`` (rospy.Time) completes a period; True if it did."""
        ns = stamp.to_nsec()
        if self.last_ns is not None:
            if ns < self.last_ns:
                for node in self.nodes:
                    node.time_jumped()
                self.next_ns = None
            elif ns - self.last_ns > 1.5 * self.period_ns:
                self.gaps += 1
                self.slower = self.slower or self.gaps >= 3    # not one gap of a start or a pause
            else:
                self.gaps = 0
        self.last_ns = ns
        if self.next_ns is not None and ns < self.next_ns:
            return False
        if self.prepare is not None:
            self.prepare(stamp)
        self.stamp = stamp
        try:
            tick_round(self.nodes, self.around, stamp)
        finally:
            self.stamp = None
        self.next_ns = (ns // self.period_ns + 1) * self.period_ns
        return True

    def now(self):
        """s, the time of the round being ticked (its message's stamp), else ROS time now: what
        the nodes of a round read as the time, so that a round does not depend on how far the
        clock has run on meanwhile (the pipelined simulator steps on while robots compute)."""
        stamp = self.stamp
        return (stamp if stamp is not None else rospy.Time.now()).to_sec()


class Crossings(object):
    """Which stamps of a stream (integer ns, in order) cross a whole multiple of a period: a
    stamp is one when a multiple of ``period_ns`` lies in (previous stamp, stamp]. The first
    stamp, and the first after one that went back (a restart), is none. ROS-free.

    The formation node's updates in lockstep (``~team_goals``) are these crossings of its
    period over the ``robot_poses`` stamps: the same stamps whenever each message comes, and
    the same as any other reader of the same stream counts after its first message."""

    def __init__(self, period_ns):
        self.period_ns = int(period_ns)
        if self.period_ns <= 0:
            raise ValueError('period must be > 0 ns, got %r' % period_ns)
        self.prev = None

    def step(self, ns):
        """True if ``ns`` crosses a multiple of the period since the previous stamp."""
        prev, self.prev = self.prev, int(ns)
        if prev is None or ns < prev:
            return False
        return ns // self.period_ns > prev // self.period_ns
