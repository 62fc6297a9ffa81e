"""A model of a lossy, laggy link, ROS-free: each message is dropped with probability ``drop``,
else delivered after a uniform random lag in [0, max_delay], in order (as TCPROS keeps it)."""
import random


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
