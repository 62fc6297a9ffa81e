"""ROS-free bookkeeping of the latest pose and goal: age, staleness and time jumps."""

POSE = 'pose'
GOAL = 'goal'


class Freshness(object):
    """Keeps the latest value of each input with its stamp (float seconds of ROS time).

    An input is usable when it exists and is at most ``timeout`` old. Time that runs backwards
    (``now`` earlier than the previous ``now``, or a stored stamp more than ``timeout`` in the
    future, as when a bag loops) drops everything stored: only fresh messages are used after.
    """

    def __init__(self, timeout, kinds=(POSE, GOAL)):
        self.timeout = float(timeout)
        self.kinds = tuple(kinds)
        self.latest = dict.fromkeys(self.kinds)
        self.last_now = None

    def clear(self):
        self.latest = dict.fromkeys(self.kinds)

    def update(self, kind, value, stamp, now):
        """Store ``value``; a zero (unset) stamp counts as received at ``now``."""
        self.latest[kind] = (value, stamp if stamp > 0.0 else now)

    def check(self, now):
        """Return (values, problems, jumped).

        ``values`` maps kind -> value when every input is fresh, else None; ``problems`` lists
        one human-readable reason per unusable input; ``jumped`` says the store was just cleared
        because time ran backwards.
        """
        jumped = self.last_now is not None and now < self.last_now
        for item in self.latest.values():
            if item is not None and item[1] - now > self.timeout:
                jumped = True
        if jumped:
            self.clear()
        self.last_now = now
        values, problems = {}, []
        for kind in self.kinds:
            item = self.latest[kind]
            if item is None:
                problems.append('%s missing' % kind)
                continue
            age = now - item[1]
            if age > self.timeout:
                problems.append('%s stale (%.2f s old > timeout %.2f s)' % (kind, age, self.timeout))
            else:
                values[kind] = item[0]
        return (values if not problems else None), problems, jumped
