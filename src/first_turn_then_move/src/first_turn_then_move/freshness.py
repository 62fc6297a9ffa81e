"""ROS-free bookkeeping of the latest pose and goal: age, staleness and time jumps."""

POSE = 'pose'
GOAL = 'goal'
MISSING, STALE, FRESH = 'missing', 'stale', 'fresh'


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

    def states(self, now):
        """Return (values, states, jumped).

        ``states`` maps kind -> (status, age): status 'fresh', 'stale' (older than ``timeout``)
        or 'missing' (nothing received since the start or the last time jump), age in s (None
        when missing); ``values`` maps kind -> value when every input is fresh, else None;
        ``jumped`` says the store was just cleared because time ran backwards.
        """
        jumped = self.last_now is not None and now < self.last_now
        for item in self.latest.values():
            if item is not None and item[1] - now > self.timeout:
                jumped = True
        if jumped:
            self.clear()
        self.last_now = now
        values, states = {}, {}
        for kind in self.kinds:
            item = self.latest[kind]
            if item is None:
                states[kind] = (MISSING, None)
                continue
            age = now - item[1]
            if age > self.timeout:
                states[kind] = (STALE, age)
            else:
                states[kind] = (FRESH, age)
                values[kind] = item[0]
        return (values if len(values) == len(self.kinds) else None), states, jumped

    def check(self, now):
        """Return (values, problems, jumped): as states(), with ``problems`` one human-readable
        reason per unusable input."""
        values, states, jumped = self.states(now)
        return values, [describe(kind, status, age, self.timeout)
                        for kind, (status, age) in states.items() if status != FRESH], jumped


def describe(kind, status, age, timeout):
    """'pose missing', 'goal stale (1.20 s old > timeout 1.00 s)'."""
    if status == MISSING:
        return '%s missing' % kind
    return '%s stale (%.2f s old > timeout %.2f s)' % (kind, age, timeout)


class InputReport(object):
    """What the controller says about its inputs, so that a healthy run reads as healthy.

    - inputs missing (nothing yet, at start-up or after a time jump): INFO once, until every
      input has been fresh;
    - an input stale while something still publishes it (a silent simulator, a stalled
      formation node) for ``grace`` s of wall time: WARN, repeated at most every
      ``warn_period`` s, then INFO once it is fresh again. Shorter stalls (a starved process on
      a loaded machine, the nodes of a launch stopping one after the other) say nothing: the
      robot stands still meanwhile all the same;
    - an input stale because nobody publishes it any more (its node stopped, as at shutdown):
      INFO once.

    report() returns a list of (level, text), level 'info' or 'warn'.
    """

    def __init__(self, timeout, warn_period=5.0, grace=1.0):
        self.timeout = timeout
        self.warn_period = warn_period
        self.grace = grace
        self.said_waiting = False
        self.episode = {}       # kind -> 'warned' | 'left': what was said since it was last fresh
        self.stale_since = {}   # kind -> wall time it was first seen stale with a publisher
        self.next_warn = {}     # kind -> wall time before which a repeat is held back

    def report(self, states, connected, now):
        """``states`` from Freshness.states; ``connected[kind]``: a publisher of it is
        connected; ``now``: wall time (s) for the grace and the throttle."""
        out = []
        missing = [k for k, (status, _) in states.items() if status == MISSING]
        if missing and not self.said_waiting:
            self.said_waiting = True
            out.append(('info', 'zero velocity until %s arrive (%s)' % (
                ' and '.join(missing), ', '.join('%s missing' % k for k in missing))))
        if all(status == FRESH for status, _ in states.values()):
            self.said_waiting = False
        resumed = []
        for kind, (status, age) in states.items():
            was = self.episode.get(kind)
            if status != STALE:
                if status == FRESH and was == 'warned':
                    resumed.append(kind)
                for d in (self.episode, self.stale_since, self.next_warn):
                    d.pop(kind, None)
            elif not connected.get(kind, True):
                self.stale_since.pop(kind, None)
                if was != 'left':
                    self.episode[kind] = 'left'
                    out.append(('info', 'zero velocity: %s stopped (no publisher of it any more)' % kind))
            else:
                since = self.stale_since.setdefault(kind, now)
                if now - since >= self.grace and now >= self.next_warn.get(kind, float('-inf')):
                    self.episode[kind] = 'warned'
                    self.next_warn[kind] = now + self.warn_period
                    out.append(('warn', 'zero velocity: %s' % describe(kind, status, age, self.timeout)))
        if resumed:
            out.append(('info', '%s fresh again' % ' and '.join(resumed)))
        return out
