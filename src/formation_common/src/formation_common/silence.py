"""When a pose stream counts as silent: one rule for every node that stops on one (the formation
node, the coordinator, each formation agent, the emergency stop). ROS-free.

A pose older than the timeout in ROS time is not enough: under simulated time at
``real_time_factor:=0`` nothing but the turtles already driven paces the simulator while the
team starts up, and it runs at a hundred times real time and more; a robot_pose delivered
25 ms late is then 2 s old in ROS time although its stream never stopped (the "turtle1 stall" of
the 50- and 100-turtle runs: turtle1, the one turtle that exists from the start, was reported
silent again and again while the others were spawned). So a stream is silent when its latest
pose is older than the timeout in ROS time and nothing has come for as long in wall time too. On
wall time (a lab's robots, ``sim:=none``) the two are one and the rule is the plain timeout.
"""


def silent(age, wall_age, timeout):
    """Whether a pose stream is silent: its latest pose ``age`` s old in ROS time, ``wall_age``
    s of wall time since it arrived, against ``timeout`` s."""
    return age > timeout and wall_age > timeout


class Latest:
    """The latest pose's time of each of several streams (by key: an agent's name or index), of
    ROS time and of wall time both, and which of them are silent by ``silent``'s rule against
    ``timeout`` s (<= 0: never): the bookkeeping of every node that stops on a silent stream."""

    def __init__(self, timeout):
        self.timeout = float(timeout)
        self._at = {}    # key -> (stamp s, wall time s it came)

    def note(self, key, stamp, wall=None):
        """Stream ``key``'s latest pose, stamped ``stamp`` s and come at wall time ``wall`` s
        (default: the stamp, on wall time). Returns the previous stamp, or None."""
        last = self._at.get(key)
        self._at[key] = (stamp, stamp if wall is None else wall)
        return None if last is None else last[0]

    def __contains__(self, key):
        return key in self._at

    def stamp(self, key):
        """The latest stamp of ``key`` (None: none yet)."""
        last = self._at.get(key)
        return None if last is None else last[0]

    def silent(self, keys, now, wall=None):
        """[(key, s since its latest stamp)] of the ``keys`` seen and silent at ROS time ``now``
        and wall time ``wall`` (default: now), in the order of ``keys``."""
        if self.timeout <= 0:
            return []
        wall = now if wall is None else wall
        return [(k, now - self._at[k][0]) for k in keys
                if k in self._at and silent(now - self._at[k][0], wall - self._at[k][1], self.timeout)]

    def forget(self):
        """Every stream counts afresh from its next pose (ROS time went back)."""
        self._at.clear()
