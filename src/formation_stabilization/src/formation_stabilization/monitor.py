"""Watching a formation form, ROS-free: shape error, when the formation was started and reached,
which agents are waited for or silent (the fields of FormationStatus). The distributed mode's
formation_coordinator uses it; it computes no goals."""
import math

import numpy as np
from formation_common import silence

from . import algorithm

HOLD = 1.0   # s the shape error must stay under tolerance for the formation to count as reached


class Monitor:
    """Latest pose of every agent (times in seconds) and the progress of the active formation."""

    def __init__(self, agents, tolerance, stale_timeout):
        self.agents = list(agents)
        self.tolerance = tolerance
        self.positions = np.zeros((len(agents), 2))
        self.latest = silence.Latest(stale_timeout)   # each agent's latest pose, by index
        self.change = 0
        self.z = None
        self.r = None
        self.error = math.nan
        self._reset_progress()

    def _reset_progress(self):
        self.started = None         # time of the first step with every pose fresh
        self.below_since = None
        self.reached = False
        self.reached_at = None

    def select(self, z, theta, counted=True):
        """A new active formation (``counted``: a change, not the start-up one)."""
        self.z = np.asarray(z, dtype=float)
        self.r = algorithm.rotation_2d(theta)
        if counted:
            self.change += 1
        self._reset_progress()

    def pose(self, i, x, y, stamp, wall=None):
        """Agent ``i``'s pose, stamped ``stamp`` and come at wall time ``wall`` (default: stamp)."""
        self.positions[i] = (x, y)
        self.latest.note(i, stamp, wall)

    def forget(self):
        """Time went backwards: every pose and the progress are dropped."""
        self.latest.forget()
        self._reset_progress()

    def waiting(self):
        return [a for i, a in enumerate(self.agents) if i not in self.latest]

    def silent(self, now, wall=None):
        """The agents whose poses are stale at ROS time ``now`` and wall time ``wall`` (default
        now): formation_common.silence's rule."""
        return [self.agents[i] for i, _ in self.latest.silent(range(len(self.agents)), now, wall)]

    def step(self, now, wall=None):
        """One look at the formation at time ``now``; returns the list of what changed:
        'started' (the first look with every pose fresh), 'reached' (under the tolerance for
        HOLD s; ``reached_at`` the time it went under), 'left' (over it again), as the central
        node counts them. The shape error is NaN until every pose is in; while an agent is silent
        it is computed from the last poses, and the formation neither starts nor is reached."""
        events = []
        if self.waiting():
            self.error = math.nan
            return events
        self.error = algorithm.shape_error(self.positions, self.z, self.r)
        if self.silent(now, wall):
            self.below_since = None
            return events
        if self.started is None:
            self.started = now
            events.append('started')
        if self.error >= self.tolerance:
            self.below_since = None
            if self.reached:
                self.reached, self.reached_at = False, None
                events.append('left')
            return events
        if self.below_since is None:
            self.below_since = now
        if not self.reached and now - self.below_since >= HOLD:
            self.reached = True
            self.reached_at = self.below_since
            events.append('reached')
        return events
