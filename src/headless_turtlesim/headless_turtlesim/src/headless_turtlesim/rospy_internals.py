"""The rospy internals the simulator uses for speed, each behind one function, with a fallback.

Written for rospy 1.15 (ROS Noetic; Debian 12 ships 1.15.15). ``Internals(enabled)`` uses them
only when ``enabled`` (the node's ``~rospy_internals`` parameter, default true) and the
installed rospy is a 1.15 release; otherwise every function takes its public-API fallback,
which behaves the same and is only slower. Each one was measured with ``bench/sim_rtf.py
--public-api`` against the default (the gains are in the package README, "rospy internals").

- ``own_clock()``: rospy subscribes every node with ``/use_sim_time`` to ``/clock``
  (``rospy.impl.simtime._clock_sub``), so the simulator would receive, deserialise and apply
  every ``/clock`` message it publishes itself: one more connection and Python callback per
  step. The internal path drops that subscription, and ``set_time(t)`` then sets rospy's time
  directly each step (``rospy.rostime._set_rostime``, which is what the subscription's callback
  calls). Fallback: keep the subscription; ``set_time`` does nothing and rospy's time in the
  simulator follows its own ``/clock`` a little late (the simulator counts its own time anyway).
- ``subscribed(pub)``: whether a publisher has any subscriber. ``get_num_connections()`` takes
  a lock (about 2 us), and ``publish()`` to nobody still serialises (about 20 us); with 100
  turtles, two checks per turtle per step. The internal path reads rospy's copy-on-write
  connection list (``pub.impl.connections``) without the lock. Fallback:
  ``get_num_connections() > 0``.
- ``unqueued_publisher(...)``: a synchronous publisher (``queue_size=None``, public API but
  deprecated, so rospy warns each time). A queued publisher hands every message to a writer
  thread per connection and yields the GIL (``time.sleep(0)``): for ``/clock`` and the poses
  that halved the step rate. Both paths use ``queue_size=None``; only the warning is silenced.

Not kept: ``rospy.core.is_shutdown_requested()`` (the node's stop flag, set by its shutdown
hook, and the public ``rospy.is_shutdown()`` cover the same moments; no speed at stake).
"""
import warnings

SUPPORTED = (1, 15)     # major, minor of the rospy these internals were read in


def rospy_version():
    """The installed rospy's version string, or None if it cannot be told."""
    try:
        from importlib import metadata
        return metadata.version('rospy')
    except Exception:       # no metadata (a source install without egg-info, say)
        pass
    try:
        import rospkg
        return rospkg.RosPack().get_manifest('rospy').version
    except Exception:
        return None


def supported(version):
    """True if ``version`` (a string such as '1.15.15') is a rospy release these internals fit."""
    try:
        parts = tuple(int(p) for p in str(version).split('.')[:2])
    except ValueError:
        return False
    return parts == SUPPORTED


class Internals:
    """The internal or the public path of each operation, chosen once at start-up."""

    def __init__(self, enabled=True, version=None):
        self.version = rospy_version() if version is None else version
        self.enabled = bool(enabled) and supported(self.version)
        self.owns_clock = False
        self._set_rostime = None
        self.subscribed = self._subscribed_internal if self.enabled else self._subscribed_public

    def describe(self):
        """One line for the start-up log."""
        if self.enabled:
            return 'rospy %s: using its internals for speed (~rospy_internals)' % self.version
        return 'rospy %s: public API only' % (self.version or 'of unknown version')

    def own_clock(self):
        """Stop rospy delivering this node's own /clock back to it; True if it did (then call
        set_time every step)."""
        if not self.enabled:
            return False
        import rospy.impl.simtime
        import rospy.rostime
        sub = getattr(rospy.impl.simtime, '_clock_sub', None)
        if sub is None or not hasattr(rospy.rostime, '_set_rostime'):
            return False
        sub.unregister()
        rospy.impl.simtime._clock_sub = None
        self._set_rostime = rospy.rostime._set_rostime
        self.owns_clock = True
        return True

    def set_time(self, t):
        """Set rospy's current time to ``t`` (a rospy.Time) when own_clock() took the clock."""
        if self._set_rostime is not None:
            self._set_rostime(t)

    @staticmethod
    def _subscribed_internal(pub):
        return bool(pub.impl.connections)

    @staticmethod
    def _subscribed_public(pub):
        return pub.get_num_connections() > 0

    @staticmethod
    def unqueued_publisher(name, data_class, **kwargs):
        """A synchronous rospy.Publisher (queue_size=None) without rospy's warning about it."""
        import rospy
        with warnings.catch_warnings():
            warnings.simplefilter('ignore', SyntaxWarning)
            return rospy.Publisher(name, data_class, queue_size=None, **kwargs)
