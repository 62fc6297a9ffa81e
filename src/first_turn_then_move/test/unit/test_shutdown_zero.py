"""first_turn_then_move's node: once rospy's shutdown has begun, every command it sends is zero,
so a tick still in flight when the shutdown hook sent its zero cannot send a motion after it."""
import rospy
import rospy.core

from first_turn_then_move.node import FirstTurnThenMoveNode


class Stub:
    """What FirstTurnThenMoveNode.publish uses of the node: the emergency stop, the publisher,
    the in-process receiver."""

    class Estop:
        active = False

    def __init__(self):
        self.estop = self.Estop()
        self.sent, self.handed = [], []
        self.pub = self
        self.on_command = lambda v, w: self.handed.append((v, w))

    def publish(self, cmd):
        self.sent.append((cmd.linear.x, cmd.angular.z))


def test_a_command_before_shutdown_goes_out_as_it_is(monkeypatch):
    monkeypatch.setattr(rospy.core, 'is_shutdown_requested', lambda: False)
    node = Stub()
    FirstTurnThenMoveNode.publish(node, 0.5, 0.25)
    assert node.sent == [(0.5, 0.25)] and node.handed == [(0.5, 0.25)]


def test_a_command_after_the_shutdown_hook_is_zero(monkeypatch):
    monkeypatch.setattr(rospy.core, 'is_shutdown_requested', lambda: True)
    node = Stub()
    FirstTurnThenMoveNode.publish(node)             # the hook's own zero
    FirstTurnThenMoveNode.publish(node, 0.5, 0.25)  # a tick that was in flight
    assert node.sent == [(0.0, 0.0), (0.0, 0.0)] and node.handed == [(0.0, 0.0), (0.0, 0.0)]
