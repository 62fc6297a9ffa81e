"""robot_nodes' side of the goals' lockstep (``~team_goals``): each round takes the goals the
formation node made from the robot_poses of the round before, and waits for them.

The formation node in lockstep (its ``~team_goals``) answers every robot_poses message robot_nodes
publishes with one formation_msgs/TeamPoses stamped as it: every goal of the update that message
made, or no names when it made none. Before each round robot_nodes waits for the answer to the
robot_poses it published last, hands every goal in it to its agent's controller (their
first_turn_then_move's on_goal: the checks of a goal message), and only then ticks. The
controllers still take any other node's goal from their goal topics (a person's, a test's), as
the separate nodes do. So the goals
a round sees depend on the stamps alone, not on whether the formation node's answer came before
or after the round, as they did when each controller took its latest goal message. A round waits only
for an answer that will come: when a node that publishes the answers (connected to robot_nodes'
subscription) was connected to robot_poses when that message went out, so that it got it and
answers it (a formation node that has just started, and has not yet got any robot_poses, is
not waited for). The wait is bounded (``wait`` wall s): an answer that does not come is
warned about, and after MISSES of them in a row no answer is waited for until one comes (the
goals then act when they come, as without the lockstep). ``Answers`` is the ROS-free part.
"""
import threading
import time

import rospy
from formation_msgs.msg import TeamPoses
from geometry_msgs.msg import PoseStamped

from formation_common.throttle import every

WAIT = 1.0            # wall s a round waits for the formation node's answer at most
MISSES = 3            # answers not come in a row after which none is waited for until one comes
LOG_PERIOD = 5.0


class Answers(object):
    """The answers come so far, by stamp (integer ns), and which one the next round needs.
    ROS-free; not thread-safe (GoalLock holds its lock around it)."""

    def __init__(self, misses=MISSES):
        self.by_stamp = {}        # ns -> the answer (any object)
        self.needed = None        # ns of the robot_poses whose answer the next round takes
        self.readers = frozenset()   # who got that robot_poses (node names)
        self.misses, self.missed = misses, 0   # answers not come in a row

    def add(self, ns, answer):
        self.by_stamp[ns] = answer
        self.missed = 0

    def published(self, ns, readers=()):
        """A robot_poses stamped ``ns`` went out to ``readers`` (the names of the nodes connected
        to it then): the next round needs its answer. A stamp that went back (a restart) drops
        every answer from after it."""
        if self.needed is not None and ns < self.needed:
            self.by_stamp = {k: v for k, v in self.by_stamp.items() if k <= ns}
        self.needed, self.readers = ns, frozenset(readers)

    def expected(self, answerers):
        """True when the next round is to wait for its answer: one of ``answerers`` (the nodes
        publishing answers now) got the robot_poses it answers, and answers have not stopped."""
        return (self.needed is not None and self.missed < self.misses
                and not self.readers.isdisjoint(answerers))

    def ready(self):
        """True when the needed answer is in (or nothing is needed)."""
        return self.needed is None or self.needed in self.by_stamp

    def miss(self):
        """The needed answer did not come in time."""
        self.missed += 1

    def take(self):
        """The answers up to the needed stamp, oldest first (removed), for the round."""
        if self.needed is None:
            return []
        keys = sorted(k for k in self.by_stamp if k <= self.needed)
        self.needed = None
        return [self.by_stamp.pop(k) for k in keys]


class GoalLock(object):
    """Subscribes the formation node's answers on ``topic`` and gives each round its goals:
    ``controllers`` {agent name: FirstTurnThenMoveNode}. ``before_round(stamp)`` for
    formation_common.tick.EventTicks' ``prepare``; ``published(stamp)`` after each robot_poses.
    ``subscriber`` the answers' subscription; ``answerers()`` the nodes that publish them, whose
    goal messages on each agent's goal topic the controllers then leave aside (they have those
    goals from the answers; the formation node sends them there to everyone else only)."""

    def __init__(self, topic, controllers, wait=WAIT):
        self.controllers = controllers
        self.wait = wait
        self.cond = threading.Condition()
        self.answers = Answers()
        self.frame_warned = False
        # every answer kept (no queue limit): each is one round's goals
        self.subscriber = rospy.Subscriber(topic, TeamPoses, self.on_answer, queue_size=None)

    def on_answer(self, msg):
        if not len(msg.names) == len(msg.poses) == len(msg.stamps):
            every(LOG_PERIOD, ('goal_lock', 'bad', id(self)), rospy.logwarn,
                  'robot_nodes: ignoring a team_goals with %d names, %d poses and %d stamps'
                  % (len(msg.names), len(msg.poses), len(msg.stamps)))
            return
        with self.cond:
            self.answers.add(msg.header.stamp.to_nsec(), msg)
            self.cond.notify_all()

    def published(self, stamp, publisher):
        """A robot_poses stamped ``stamp`` went out on ``publisher`` (a rospy.Publisher)."""
        readers = [c.endpoint_id for c in publisher.impl.connections]   # each subscriber's node name
        with self.cond:
            self.answers.published(stamp.to_nsec(), readers)

    def answerers(self):
        """The names of the nodes that publish answers to this subscription now (from each
        connection's header; one not yet through its handshake is left out)."""
        return {getattr(c, 'header', None) and c.header.get('callerid') for c in self.subscriber.impl.connections} - {None}

    def before_round(self, stamp):
        """Waits (bounded) for the answer to the last robot_poses, then hands its goals over."""
        answerers = self.answerers()
        with self.cond:
            if self.answers.expected(answerers):
                deadline = time.monotonic() + self.wait
                while not self.answers.ready() and not rospy.is_shutdown():
                    left = deadline - time.monotonic()
                    if left <= 0:
                        self.answers.miss()
                        every(LOG_PERIOD, ('goal_lock', 'late', id(self)), rospy.logwarn,
                              'robot_nodes: no team_goals answer from %s to the robot_poses of %.3f s within '
                              '%g s%s' % (', '.join(sorted(answerers)), self.answers.needed / 1e9, self.wait,
                                          '' if self.answers.missed < self.answers.misses else
                                          ': the goals act when they come until it answers again'))
                        break
                    self.cond.wait(min(left, 0.1))
            taken = self.answers.take()
        for msg in taken:
            self.hand_over(msg)

    def hand_over(self, msg):
        """Every goal of one answer to its agent's controller, as a goal message."""
        for name, p, t in zip(msg.names, msg.poses, msg.stamps):
            node = self.controllers.get(name)
            if node is None:
                continue
            goal = PoseStamped()
            goal.header.stamp = t
            goal.header.frame_id = msg.header.frame_id
            goal.pose.position.x, goal.pose.position.y = p.x, p.y
            goal.pose.orientation.w = 1.0
            node.on_goal(goal)
