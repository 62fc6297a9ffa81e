"""Log lines throttled in wall time, per key. ROS-free: the caller passes the log function
(``rospy.logwarn``...).

rospy's ``logwarn_throttle`` and its kin count the period in ROS time and per line of code.
Under a simulated clock that runs 50x faster than real time a 5 s throttle lets a line through
ten times a wall second (a simulator free-running at 80x while a hundred turtles are spawned
did); and one line that logs for many robots, or many kinds of fault, lets the first hide the
others for the period. ``every`` counts wall time (time.monotonic: it never goes back, whatever
the simulated clock does) and keeps one period per key: give a key per kind of fault and, where
one process hosts many robots (robot_nodes), per robot.
"""
import math
import threading
import time


class Throttle:
    """Per key, at most one ``ready`` per period of ``clock`` (wall seconds by default)."""

    def __init__(self, clock=time.monotonic):
        self.clock = clock
        self.lock = threading.Lock()
        self.next = {}

    def ready(self, key, period):
        """True, and the key's next ``period`` s begins, when its last True is that long ago or
        there was none; False otherwise."""
        now = self.clock()
        with self.lock:
            if now < self.next.get(key, -math.inf):
                return False
            self.next[key] = now + float(period)
            return True


_SHARED = Throttle()


def every(period, key, log, text):
    """``log(text)`` unless ``key`` was logged less than ``period`` wall seconds ago (one table of
    keys for the process: make them unique, e.g. (node label, kind, robot)). Returns whether it
    logged."""
    if not _SHARED.ready(key, period):
        return False
    log(text)
    return True
