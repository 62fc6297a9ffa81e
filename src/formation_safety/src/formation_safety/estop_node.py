"""The emergency_stop node: one service and one latched topic that stop every robot, in every mode.

Offers /set_emergency_stop (std_srvs/SetBool: true stops every robot, false releases) and
publishes /emergency_stop (std_msgs/Bool, latched: true while every robot is held stopped) and
~reason (std_msgs/String, latched: why). Every node that is a robot's last layer before its base
(its safety filter, the central filter, or first_turn_then_move when no filter follows it)
listens to /emergency_stop (formation_common.estop) and commands zero while it is true, at its
own rate, so a base with a command timeout stays stopped too. It also stops by itself when a
robot's robot_pose has been silent for longer than ~pose_timeout (armed once the formation has
started, per the formation node's ~status: not while the team starts up and spawn_agents places
the turtles), and a release is refused while one is silent, naming it (formation_safety.estop).

Private parameters (defaults):
    ~agents        the robots' names (default: those of the formation node's latched status)
    ~pose_timeout  s without a robot_pose, of ROS time and of wall time both, before it stops
                   everything (1.0; 0: never): one that only lags a fast simulated clock is not silent
    ~rate          checks per second, ROS time (20.0)
    ~auto_release  a stop this node tripped itself ends once every robot's robot_pose is back
                   (false: it stays until released; a stop asked for always does)
    ~robot_poses   a formation_msgs/TeamPoses topic with every robot_pose ('': none, one
                   <agent>/robot_pose subscription each)

Subscribes <agent>/robot_pose (geometry_msgs/PoseStamped) per agent, or with ~robot_poses
that one formation_msgs/TeamPoses (every robot_pose of a control period: robot_nodes'
~robot_poses), and formation_stabilization/status (formation_msgs/FormationStatus).
"""
import sys
import threading
import time

import rospy
from geometry_msgs.msg import PoseStamped
from std_msgs.msg import Bool, String
from std_srvs.srv import SetBool, SetBoolResponse

from formation_common import params as checks
from formation_common.estop import TOPIC
from formation_common.status import StatusWatcher, configured_agents, started
from formation_common.tick import run_ticks
from formation_msgs.msg import TeamPoses
from formation_safety.estop import EmergencyStop


class EmergencyStopNode:
    def __init__(self, agents, pose_timeout, auto_release=False, robot_poses=None):
        self.lock = threading.Lock()
        self.state = EmergencyStop(agents, pose_timeout, auto_release)
        self.pub = rospy.Publisher(TOPIC, Bool, queue_size=1, latch=True)
        self.reason_pub = rospy.Publisher('~reason', String, queue_size=1, latch=True)
        self.publish()
        self.agents = set(agents)
        if robot_poses:      # every robot_pose of a period in one message (robot_nodes' ~robot_poses)
            self.subs = [rospy.Subscriber(robot_poses, TeamPoses, self.on_team, queue_size=1)]
        else:
            self.subs = [rospy.Subscriber('%s/robot_pose' % a, PoseStamped, self.on_pose, a, queue_size=1)
                         for a in agents]
        self.srv = rospy.Service('/set_emergency_stop', SetBool, self.on_set)
        # armed once the formation has started (every robot seen, the first goals out): not while
        # the team starts up or spawn_agents places the turtles
        self.status = StatusWatcher(on_status=self.on_status)

    def on_status(self, st):
        if started(st) and not self.state.armed:
            with self.lock:
                self.state.arm()
            rospy.loginfo('emergency_stop: armed (the formation has started): a robot whose robot_pose is silent '
                          'for over %g s stops them all' % self.state.pose_timeout)

    def publish(self):
        self.reason_pub.publish(String(self.state.reason))    # first: it says why the stop came
        self.pub.publish(Bool(self.state.stopped))

    def on_pose(self, msg, agent):
        with self.lock:
            self.state.pose(agent, rospy.get_time(), time.monotonic())

    def on_team(self, msg):
        now, wall = rospy.get_time(), time.monotonic()
        with self.lock:
            for agent in msg.names:
                if agent in self.agents:
                    self.state.pose(agent, now, wall)

    def on_set(self, req):
        with self.lock:
            was = self.state.stopped
            ok, message = self.state.request(bool(req.data), rospy.get_time(), time.monotonic())
            if self.state.stopped != was:
                self.publish()
                (rospy.logwarn if self.state.stopped else rospy.loginfo)('emergency_stop: %s' % message)
            elif not ok:
                rospy.logwarn('emergency_stop: %s' % message)
        return SetBoolResponse(success=ok, message=message)

    def tick(self):
        with self.lock:
            reason = self.state.reason
            change = self.state.check(rospy.get_time(), time.monotonic())
            if change:
                self.publish()
            if change == 'stopped':
                rospy.logerr('emergency_stop: every robot stopped: %s' % self.state.reason)
            elif change == 'released':
                rospy.logwarn('emergency_stop: released by itself, every robot seen again (it was: %s)' % reason)

    def time_jumped(self):
        with self.lock:
            self.state.forget()


def main():
    """Runs the emergency_stop node until shutdown (see the module docstring)."""
    rospy.init_node('emergency_stop')
    agents = configured_agents()
    timeout, rate = rospy.get_param('~pose_timeout', 1.0), rospy.get_param('~rate', 20.0)
    auto_release = rospy.get_param('~auto_release', False)
    robot_poses = rospy.get_param('~robot_poses', '')
    problems = checks.named('~', [('agents', checks.names(agents)),
                                  ('auto_release', None if isinstance(auto_release, bool) else
                                   'must be true or false, got %r' % (auto_release,)),
                                  ('pose_timeout', checks.number(timeout, at_least=0.0)),
                                  ('rate', checks.number(rate, above=0.0)),
                                  ('robot_poses', checks.optional_topic(robot_poses))])
    if problems:
        for name, reason in problems:
            rospy.logfatal('emergency_stop: bad parameter %s: %s' % (name, reason))
        sys.exit(1)
    node = EmergencyStopNode(agents, float(timeout), auto_release, robot_poses)
    rospy.loginfo('emergency_stop: %d robots, pose timeout %g s%s; /set_emergency_stop true stops them all'
                  % (len(agents), float(timeout), ', released by itself when they are seen again' if auto_release else ''))
    threading.Thread(target=run_ticks, args=([node], float(rate)), name='ticks', daemon=True).start()
    rospy.spin()
