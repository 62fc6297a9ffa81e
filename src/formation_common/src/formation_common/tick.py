"""The tick of every driver in ROS time (controllers, formation nodes, filters, scenario):
rospy.Rate without its two slips under simulated time, and the loop that ticks nodes on it."""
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


def run_ticks(nodes, rate_hz, around=None):
    """Call tick() of every one of ``nodes`` at ``rate_hz`` (ROS time) until shutdown; a jump
    of ROS time backwards drops what each had stored. ``around`` (robot_nodes' CommandBatch): its
    begin() before each round of ticks and end() after it, in this thread."""
    rate = TickRate(rate_hz)
    while not rospy.is_shutdown():
        if around is not None:
            around.begin()
        try:
            for node in nodes:
                node.tick()
        finally:
            if around is not None:
                around.end()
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
