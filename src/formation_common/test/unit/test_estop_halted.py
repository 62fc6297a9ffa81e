"""formation_common.estop.halted: a robot's last layer sends zero while the emergency stop is on,
and once rospy's shutdown has begun (after the shutdown hooks' zero, no motion)."""
import rospy.core

from formation_common import estop


class Listener:
    def __init__(self, active):
        self.active = active


def test_halted_while_the_emergency_stop_is_on(monkeypatch):
    monkeypatch.setattr(rospy.core, 'is_shutdown_requested', lambda: False)
    assert estop.halted(Listener(True))
    assert not estop.halted(Listener(False))


def test_halted_once_shutdown_has_begun(monkeypatch):
    monkeypatch.setattr(rospy.core, 'is_shutdown_requested', lambda: True)
    assert estop.halted(Listener(False))
