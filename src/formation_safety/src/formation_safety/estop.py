"""The emergency stop's state (no ROS imports; the emergency_stop node wraps it).

Stopped or not, and why. It stops when asked, and by itself when a robot's localization has gone
silent for longer than ``pose_timeout``, once armed (the node arms it when the formation has
started: every robot seen, the first goals out; a team still starting up, a turtle being spawned
or placed, is not stopped) and for a robot whose first pose has come. It stays stopped until a release is asked for, and a release
is refused while any robot is still silent, naming it: a robot nobody can see must not be
driven. Times are seconds on one clock (ROS time in the node).
"""
from formation_common import silence


class EmergencyStop:
    """``pose(name, t)`` for each localization message, ``check(t)`` periodically,
    ``request(stop, t)`` for the service; ``stopped`` and ``reason`` are the state."""

    def __init__(self, agents, pose_timeout, auto_release=False, armed=False):
        if not pose_timeout >= 0:
            raise ValueError('pose_timeout must be >= 0 s (0: no stop on a silent localization), got %r'
                             % (pose_timeout,))
        self.agents = list(agents)
        self.pose_timeout = float(pose_timeout)
        self.last = silence.Latest(self.pose_timeout)   # each agent's latest pose
        self.auto_release = bool(auto_release)
        self.stopped = False
        self.reason = ''
        self.by_silence = False      # the stop is one this tripped itself
        self.armed = bool(armed)     # trips by itself only once armed

    def pose(self, name, t, wall=None):
        """A localization message of ``name`` at ROS time ``t`` (and wall time ``wall``; default t)."""
        if name in self.agents:
            self.last.note(name, t, wall)

    def forget(self):
        """Time went back (a restarted simulator): every robot counts afresh from its next pose."""
        self.last.forget()

    def arm(self):
        """From now on a silent localization stops every robot."""
        self.armed = True

    def silent(self, t, wall=None):
        """[(agent, seconds since its last pose)] of the robots silent past the timeout, in ROS
        time and in wall time both: a localization that only lags the simulated clock (a loaded
        machine at real_time_factor 0) still publishes, and is not silent. On wall time the two
        are one."""
        return self.last.silent(self.agents, t, wall)

    def check(self, t, wall=None):
        """'stopped' when a seen robot's localization has been silent too long, 'released' when
        (auto_release) a stop tripped so ends because every robot is seen again, else None."""
        silent = self.silent(t, wall)
        if self.stopped:
            if self.by_silence and self.auto_release and not silent:
                self.stopped, self.by_silence, self.reason = False, False, ''
                return 'released'
            return None
        if not silent or not self.armed:
            return None
        self.stopped, self.by_silence = True, True
        self.reason = 'localization silent: %s (pose_timeout %.2f s)' % (
            ', '.join('%s for %.2f s' % s for s in silent), self.pose_timeout)
        return 'stopped'

    def request(self, stop, t, wall=None):
        """(ok, message) for a request to stop (True) or release (False)."""
        if stop:
            was = self.stopped
            self.stopped, self.reason = True, 'requested' if not was else self.reason
            self.by_silence = False      # asked for: only a release ends it
            return True, 'emergency stop: every robot held' + (' (already: %s)' % self.reason if was else '')
        if not self.stopped:
            return True, 'not stopped'
        silent = self.silent(t, wall)
        if silent:
            return False, ('cannot release: localization still silent: %s (pose_timeout %.2f s)'
                           % (', '.join('%s for %.2f s' % s for s in silent), self.pose_timeout))
        self.stopped, self.by_silence, self.reason = False, False, ''
        return True, 'released'
