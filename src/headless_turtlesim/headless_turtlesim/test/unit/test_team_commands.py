"""The simulator's ~team_cmd_vel: each entry of a formation_msgs/TeamCommands is taken as a
message on the named turtle's cmd_vel, at the step the message came (no master: the callback
on a fake world)."""
import rospy
from formation_msgs.msg import TeamCommands
from geometry_msgs.msg import Twist

from headless_turtlesim import node
from headless_turtlesim.kinematics import DT
from headless_turtlesim.pacing import STEP_NS, Pipeline


class Turtle:
    def __init__(self, name):
        self.name, self.alive, self.got = name, True, []

    def command(self, world, msg, step, tick=None):
        self.got.append((msg.linear.x, msg.angular.z, step) + (() if tick is None else (tick,)))


class World:
    def __init__(self, *names):
        self.turtles = [Turtle(n) for n in names]
        self.step_count = 7
        self.pipeline = None


def batch(**cmds):
    msg = TeamCommands()
    for name, (v, w) in cmds.items():
        t = Twist()
        t.linear.x, t.angular.z = v, w
        msg.names.append(name)
        msg.commands.append(t)
    return msg


def test_each_named_turtle_takes_its_command_at_the_batchs_step(monkeypatch):
    subs = []
    monkeypatch.setattr(rospy, 'Subscriber', lambda topic, cls, cb, **kw: subs.append((topic, cls, cb, kw)))
    world = World('turtle0', 'turtle1', 'turtle2')
    node.subscribe_team_commands(world, '/team_cmd_vel')
    topic, cls, cb, kw = subs[0]
    assert topic == '/team_cmd_vel' and cls is TeamCommands and kw['queue_size'] is None
    cb(batch(turtle1=(0.5, 0.1), turtle0=(0.2, -0.3), turtle9=(1.0, 1.0)))   # turtle9: no such turtle
    t0, t1, t2 = world.turtles
    assert t0.got == [(0.2, -0.3, 7)] and t1.got == [(0.5, 0.1, 7)] and t2.got == []
    world.turtles[0].alive = False               # killed while the message was on its way
    cb(batch(turtle0=(9.0, 9.0)))
    assert len(t0.got) == 1


def test_a_malformed_batch_is_ignored(monkeypatch):
    subs = []
    monkeypatch.setattr(rospy, 'Subscriber', lambda topic, cls, cb, **kw: subs.append(cb))
    warned = []
    monkeypatch.setattr(rospy, 'logwarn_throttle', lambda period, text: warned.append(text))
    world = World('turtle0')
    node.subscribe_team_commands(world, '/team_cmd_vel')
    msg = batch(turtle0=(1.0, 0.0))
    msg.names.append('turtle1')
    subs[0](msg)
    assert world.turtles[0].got == [] and '2 names and 1 commands' in warned[0]


def test_pipelined_a_stamped_batch_names_the_tick_it_answers(monkeypatch):
    subs = []
    monkeypatch.setattr(rospy, 'Subscriber', lambda topic, cls, cb, **kw: subs.append(cb))
    world = World('turtle0')
    world.pipeline = Pipeline(0.05, DT)
    node.subscribe_team_commands(world, '/team_cmd_vel')
    msg = batch(turtle0=(1.0, 0.0))
    ns = 5 * STEP_NS
    msg.header.stamp = rospy.Time(ns // 1000000000, ns % 1000000000)
    subs[0](msg)
    subs[0](batch(turtle0=(2.0, 0.0)))          # unstamped: acts at the step it came
    assert world.turtles[0].got == [(1.0, 0.0, 7, 5), (2.0, 0.0, 7)]
