"""headless_turtlesim.rospy_internals: the version check and both paths of each function.

rospy is imported (it is a Python module), but no node is started: the publishers are fakes
with the attributes each path reads."""
import warnings

import pytest

from headless_turtlesim import rospy_internals
from headless_turtlesim.rospy_internals import Internals, rospy_version, supported


class FakeImpl:
    def __init__(self, connections):
        self.connections = connections


class FakePub:
    def __init__(self, connections):
        self.impl = FakeImpl(connections)
        self.locked_calls = 0

    def get_num_connections(self):
        self.locked_calls += 1
        return len(self.impl.connections)


@pytest.mark.parametrize('version, ok', [('1.15.15', True), ('1.15.0', True), ('1.16.0', False),
                                         ('1.14.13', False), ('2.0', False), (None, False), ('', False),
                                         ('garbage', False)])
def test_version_check(version, ok):
    assert supported(version) is ok


def test_the_installed_rospy_is_the_one_written_for():
    # Debian 12's ros_comm 1.15.15: if this fails, re-read the internals for the new rospy
    assert supported(rospy_version()), rospy_version()


@pytest.mark.parametrize('enabled, version, internal', [(True, '1.15.15', True), (False, '1.15.15', False),
                                                        (True, '1.16.2', False), (True, None, False)])
def test_each_path_is_chosen_once(enabled, version, internal):
    i = Internals(enabled, version=version or '')
    assert i.enabled is internal
    assert ('internals' in i.describe()) is internal
    pub, idle = FakePub([object()]), FakePub([])
    assert i.subscribed(pub) is True and i.subscribed(idle) is False
    # the internal path reads the list without rospy's lock; the public one asks rospy
    assert (pub.locked_calls + idle.locked_calls == 0) is internal


def test_public_path_leaves_the_clock_alone(monkeypatch):
    import rospy.impl.simtime
    sentinel = object()
    monkeypatch.setattr(rospy.impl.simtime, '_clock_sub', sentinel, raising=False)
    i = Internals(False, version='1.15.15')
    assert i.own_clock() is False
    assert rospy.impl.simtime._clock_sub is sentinel
    i.set_time(rospy.Time(5))             # a no-op on the public path


def test_internal_path_takes_the_clock(monkeypatch):
    import rospy.impl.simtime
    import rospy.rostime

    class Sub:
        unregistered = False

        def unregister(self):
            Sub.unregistered = True
    monkeypatch.setattr(rospy.impl.simtime, '_clock_sub', Sub(), raising=False)
    got = []
    monkeypatch.setattr(rospy.rostime, '_set_rostime', got.append)
    i = Internals(True, version='1.15.15')
    assert i.own_clock() is True
    assert Sub.unregistered and rospy.impl.simtime._clock_sub is None
    i.set_time(rospy.Time(7))
    assert got == [rospy.Time(7)]


def test_internal_path_without_a_clock_subscription(monkeypatch):
    import rospy.impl.simtime
    monkeypatch.setattr(rospy.impl.simtime, '_clock_sub', None, raising=False)     # no /use_sim_time
    i = Internals(True, version='1.15.15')
    assert i.own_clock() is False
    i.set_time(rospy_internals)            # not called: would raise in rospy (not a Time)


def test_unqueued_publisher_is_synchronous_and_quiet(monkeypatch):
    import rospy
    made = {}

    class Pub:
        def __init__(self, name, data_class, queue_size='unset', **kw):
            made.update(name=name, queue_size=queue_size)
            warnings.warn('explicit queue_size', SyntaxWarning)
    monkeypatch.setattr(rospy, 'Publisher', Pub)
    with warnings.catch_warnings(record=True) as w:
        warnings.simplefilter('always')
        Internals.unqueued_publisher('/clock', object)
    assert made == {'name': '/clock', 'queue_size': None}
    assert not [x for x in w if issubclass(x.category, SyntaxWarning)]
