"""formation_bringup.goal_lock (no master): which answers of the formation node a round takes,
and the wait for them."""
import threading
import time

import rospy
from formation_msgs.msg import TeamPoses
from geometry_msgs.msg import Pose2D

from formation_bringup.goal_lock import Answers, GoalLock


def test_a_round_takes_the_answer_to_the_robot_poses_before_it():
    a = Answers()
    assert a.ready() and a.take() == []          # nothing published yet
    a.published(100)
    assert not a.ready()
    a.add(100, 'goals of 100')
    assert a.ready() and a.take() == ['goals of 100'] and a.ready()


def test_older_answers_come_along_in_order_and_newer_wait():
    a = Answers()
    a.add(300, 'c')          # an answer may come before robot_nodes noted its robot_poses
    a.add(100, 'a')
    a.add(200, 'b')
    a.published(200)
    assert a.take() == ['a', 'b']
    a.published(300)
    assert a.take() == ['c']


def test_a_time_going_back_drops_the_answers_from_after_it():
    a = Answers()
    a.add(500, 'old run')
    a.published(500)
    a.published(50)          # the simulator restarted
    a.add(50, 'new run')
    assert a.take() == ['new run']


def test_only_an_answer_that_will_come_is_waited_for():
    a = Answers(misses=2)
    a.published(100, ['/emergency_stop'])                  # the formation node did not get it
    assert not a.expected({'/formation_stabilization'})
    a.published(200, ['/emergency_stop', '/formation_stabilization'])
    assert a.expected({'/formation_stabilization'}) and not a.expected(set())   # none answering now
    a.miss()
    assert a.expected({'/formation_stabilization'})
    a.miss()                                               # two in a row: no more waiting
    assert not a.expected({'/formation_stabilization'})
    a.add(200, 'late')                                     # until an answer comes
    assert a.expected({'/formation_stabilization'})


class Controller:
    def __init__(self):
        self.goals = []

    def on_goal(self, msg):
        self.goals.append((msg.header.stamp.to_nsec(), msg.header.frame_id, msg.pose.position.x,
                           msg.pose.position.y, msg.pose.orientation.w))


class Conn:
    def __init__(self, name):
        self.endpoint_id, self.header = name, {'callerid': name}


class Impl:
    def __init__(self, names):
        self.connections = [Conn(n) for n in names]


class Topic:
    """A rospy Publisher's or Subscriber's stand-in: its connections' node names."""

    def __init__(self, names):
        self.impl = Impl(names)


FORMATION = '/formation_stabilization'
POSES = Topic([FORMATION, '/emergency_stop'])     # robot_nodes' robot_poses and who reads it


def lock_for(controllers, answerers=(FORMATION,), wait=1.0, misses=3):
    """A GoalLock without its subscription (no master): the answers handed in by hand."""
    lock = GoalLock.__new__(GoalLock)
    lock.controllers, lock.wait, lock.cond = controllers, wait, threading.Condition()
    lock.answers = Answers(misses)
    lock.subscriber = Topic(answerers)
    return lock


def answer(ns, goals):
    msg = TeamPoses()
    msg.header.stamp = rospy.Time(0, ns)
    msg.header.frame_id = 'world'
    for name, (x, y) in goals.items():
        msg.names.append(name)
        msg.poses.append(Pose2D(x, y, 0.0))
        msg.stamps.append(rospy.Time(0, ns))
    return msg


def test_each_goal_goes_to_its_agents_controller_as_a_goal_message():
    c0, c1 = Controller(), Controller()
    lock = lock_for({'turtle0': c0, 'turtle1': c1})
    lock.on_answer(answer(112000000, {'turtle0': (1.0, 2.0), 'turtle1': (3.0, 4.0), 'turtle9': (5.0, 5.0)}))
    lock.published(rospy.Time(0, 112000000), POSES)
    lock.before_round(rospy.Time(0, 160000000))
    assert c0.goals == [(112000000, 'world', 1.0, 2.0, 1.0)] and c1.goals == [(112000000, 'world', 3.0, 4.0, 1.0)]
    # an answer with no names (no update from that robot_poses) gives nothing
    lock.on_answer(answer(160000000, {}))
    lock.published(rospy.Time(0, 160000000), POSES)
    lock.before_round(rospy.Time(0, 208000000))
    assert len(c0.goals) == 1


def test_the_round_waits_for_a_late_answer():
    c0 = Controller()
    lock = lock_for({'turtle0': c0})
    lock.published(rospy.Time(0, 64000000), POSES)
    late = threading.Timer(0.2, lock.on_answer, [answer(64000000, {'turtle0': (1.0, 1.0)})])
    late.start()
    t0 = time.monotonic()
    lock.before_round(rospy.Time(0, 112000000))
    assert time.monotonic() - t0 >= 0.15
    assert c0.goals == [(64000000, 'world', 1.0, 1.0, 1.0)]


def test_answers_that_stop_are_waited_for_misses_times_then_not_until_one_comes():
    c0 = Controller()
    lock = lock_for({'turtle0': c0}, wait=0.2, misses=2)
    for k in (4, 7):                                       # the formation node hangs: 0.2 s twice
        lock.published(rospy.Time(0, k * 16000000), POSES)
        t0 = time.monotonic()
        lock.before_round(rospy.Time(0, (k + 3) * 16000000))
        assert 0.15 <= time.monotonic() - t0 < 1.0
    lock.published(rospy.Time(0, 160000000), POSES)
    t0 = time.monotonic()
    lock.before_round(rospy.Time(0, 208000000))            # not a third time
    assert time.monotonic() - t0 < 0.1
    lock.on_answer(answer(160000000, {'turtle0': (2.0, 2.0)}))   # it answers again: waited for again
    assert lock.answers.expected({FORMATION}) is False     # (nothing needed now)
    lock.published(rospy.Time(0, 208000000), POSES)
    assert lock.answers.expected({FORMATION})
    lock.on_answer(answer(208000000, {'turtle0': (3.0, 3.0)}))
    lock.before_round(rospy.Time(0, 256000000))
    assert c0.goals == [(160000000, 'world', 2.0, 2.0, 1.0), (208000000, 'world', 3.0, 3.0, 1.0)]


def test_no_wait_for_a_formation_node_that_did_not_get_the_robot_poses():
    lock = lock_for({'turtle0': Controller()})
    lock.published(rospy.Time(0, 64000000), Topic(['/emergency_stop']))
    t0 = time.monotonic()
    lock.before_round(rospy.Time(0, 112000000))
    assert time.monotonic() - t0 < 0.1
