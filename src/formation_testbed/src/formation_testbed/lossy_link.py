"""A model of a lossy, laggy link, ROS-free: each message is dropped with probability ``drop``,
else delivered after a uniform random lag in [0, max_delay], in order (as TCPROS keeps it).
``LossyRelay`` is the lossy_relay node's path from ``in`` to ``out`` through such a link, with
the clock, the sleep and the publisher handed in (the node gives it rospy's; a test its own)."""
import collections
import random
import threading


class LossyLink:
    def __init__(self, drop, max_delay, seed=0):
        if not 0.0 <= drop < 1.0:
            raise ValueError('drop must be in [0, 1), got %r' % (drop,))
        if not 0.0 <= max_delay < float('inf'):
            raise ValueError('max_delay must be finite and >= 0, got %r' % (max_delay,))
        self.drop, self.max_delay = drop, max_delay
        self.rng = random.Random(seed)
        self.last_release = float('-inf')
        self.sent = self.dropped = 0

    def admit(self, now):
        """When a message offered at ``now`` is to be delivered, or None when it is lost."""
        self.sent += 1
        if self.rng.random() < self.drop:
            self.dropped += 1
            return None
        release = max(now + self.rng.uniform(0.0, self.max_delay), self.last_release)
        self.last_release = release
        return release


class LossyRelay:
    """Messages offered (``offer``, the subscriber's callback) go through ``link``; ``run``
    publishes the ones it delivers, each at its release time. The link delivers in order
    (release times never decrease), so the queue's head is always the next message due: one
    thread (``run``) sleeps until it is, woken by ``offer`` when the queue was empty."""

    def __init__(self, link):
        self.link = link
        self.queue = collections.deque()
        self.cond = threading.Condition()

    def offer(self, msg, now):
        """A message in at ``now``: queued for its release time, or lost. Returns the release
        time (None: lost)."""
        with self.cond:
            release = self.link.admit(now)
            if release is not None:
                self.queue.append((release, msg))
                self.cond.notify()
            return release

    def run(self, publish, get_time, sleep, running):
        """Publishes (``publish(msg)``) every queued message at its release time while
        ``running()``. ``sleep(dt)`` waits ``dt`` (<= 0: not at all) on the clock ``get_time``
        reads, and returns False to stop (shutdown)."""
        while running():
            with self.cond:
                if not self.queue:
                    self.cond.wait(1.0)     # woken by the next message; the 1 s only re-checks running
                if not self.queue:
                    continue
                release, msg = self.queue[0]
            if not sleep(release - get_time()):
                break
            with self.cond:
                self.queue.popleft()
            publish(msg)
