"""The pause of ``~set_paused`` (std_srvs/SetBool on the formation node and the coordinator),
ROS-free: while paused every robot's goal is where it was when the pause came, so that each
controller brings its robot to rest there and equation (1) does not move it on. A robot whose
pose was not in yet is held where it is first seen. On resume the goals of equation (1) start
again from wherever the robots are then (the algorithm converges from any start)."""
import numpy as np


class Hold:
    """Where each robot (any hashable key: an index, a name) is held while paused."""

    def __init__(self):
        self.at = None      # None: not paused; else key -> (x, y) of its hold

    @property
    def paused(self):
        return self.at is not None

    def pause(self, positions):
        """Pause at ``positions`` (a mapping key -> (x, y) of the robots seen so far). Pausing
        while paused keeps the first holds: a second request does not creep the robots on."""
        if self.at is None:
            self.at = {k: np.array(v, dtype=float) for k, v in positions.items()}

    def resume(self):
        self.at = None

    def forget(self):
        """ROS time went back (a restarted simulator): each robot is held where it is next seen."""
        if self.at is not None:
            self.at = {}

    def goal(self, key, position):
        """The goal of robot ``key`` now at ``position`` while paused: its hold."""
        if key not in self.at:
            self.at[key] = np.array(position, dtype=float)
        return self.at[key].copy()
