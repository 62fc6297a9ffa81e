"""ROS glue shared by the formation node, the coordinator and formation_agent: reading a node's
private configuration, the robot poses in (one <agent>/robot_pose each, or every one of a
period in one ~robot_poses message), the formation services ~set_formation and ~set_rotation,
the pause (~set_paused and ~paused), the ~status
message of the two nodes that publish one, and the periodic loop of the nodes that tick.

What is refused and why is config's (ROS-free, unit-tested): config.from_params /
distributed.agent_config for the parameters, config.requested_formation /
config.requested_rotation for the requests. Here only the logging and the responses.
"""
import math
import sys

import numpy as np
import rospy

from geometry_msgs.msg import PoseStamped
from std_msgs.msg import Bool
from std_srvs.srv import SetBool, SetBoolResponse

from formation_common.throttle import every
from formation_common.tick import TickRate
from formation_stabilization import config
from formation_msgs.msg import FormationStatus, TeamPoses
from formation_msgs.srv import (SetFormation, SetFormationResponse, SetRotation,
                                         SetRotationResponse)


def read_private_config(known, parse, who):
    """``parse(params)`` of the node's private parameters (a dict without '~'), after a warning
    for each one not in ``known``; a ConfigError is fatal: logfatal naming the parameter
    ('``who`` refuses its configuration: ~h: must be < 1, got 1.5'), exit 1."""
    params = rospy.get_param('~', {})
    for key in sorted(set(params) - set(known)):
        rospy.logwarn('unknown parameter ~%s ignored' % key)
    try:
        cfg = parse(params)
    except config.ConfigError as e:
        rospy.logfatal('%s refuses its configuration: %s' % (who, e))
        sys.exit(1)
    for text in getattr(cfg, 'warnings', ()):
        rospy.logwarn(text)
    return cfg


def subscribe_robot_poses(cfg, take, after=None):
    """The robot poses of ``cfg.agents`` in: ``take(i, x, y, frame_id, stamp)`` for agent i's
    each. One <agent>/robot_pose (geometry_msgs/PoseStamped) subscription per agent, or with
    ``cfg.robot_poses`` that one formation_msgs/TeamPoses (every robot_pose of a control period
    in one message: robot_nodes' ~robot_poses), names not in the team ignored. Returns the
    subscription of each agent, by index (the one shared subscription n times), whose
    connections say whether its publisher is still there. ``after(msg)``: called with each
    TeamPoses once its poses are taken (the formation node's lockstep, ``cfg.team_goals``),
    which then keeps every message (no queue limit): each one is an update's input."""
    if cfg.robot_poses:
        index = {name: i for i, name in enumerate(cfg.agents)}
        key = ('robot_poses', object())

        def on_team(msg):
            if not len(msg.names) == len(msg.poses) == len(msg.stamps):
                every(5.0, key, rospy.logwarn, 'ignoring a %s with %d names, %d poses and %d stamps'
                      % (cfg.robot_poses, len(msg.names), len(msg.poses), len(msg.stamps)))
                return
            for name, p, t in zip(msg.names, msg.poses, msg.stamps):
                i = index.get(name)
                if i is not None:
                    take(i, p.x, p.y, msg.header.frame_id, t)
            if after is not None:
                after(msg)
        return [rospy.Subscriber(cfg.robot_poses, TeamPoses, on_team,
                                 queue_size=None if after is not None else 1)] * cfg.n

    def on_pose(msg, i):
        p = msg.pose.position
        take(i, p.x, p.y, msg.header.frame_id, msg.header.stamp)
    return [rospy.Subscriber('%s/robot_pose' % a, PoseStamped, on_pose, i, queue_size=1)
            for i, a in enumerate(cfg.agents)]


def advertise_formation_services(cfg, dim, current, select, followers=''):
    """Offers ~set_formation and ~set_rotation for a node configured with ``cfg`` (a
    config.Config). ``current()`` gives the active (name, Z*, theta); ``select(name, z, theta)``
    makes another one active. A refused request gets success false and the reason (a warning
    too); ``followers`` ends the log line of an accepted formation."""
    def on_set_formation(req):
        asked, why = config.requested_formation(cfg, req.name, req.positions, dim)
        if why is not None:
            rospy.logwarn('set_formation refused: %s' % why)
            return SetFormationResponse(False, why)
        name, z = asked
        select(name, z, current()[2])
        rospy.loginfo("formation set to '%s'%s" % (name, followers))
        crowded = config.spacing_problem(z, cfg.agents, cfg.safety_distance)[1]
        if crowded:
            rospy.logwarn("formation '%s': %s" % (name, crowded))
            return SetFormationResponse(True, "formation '%s' active; warning: %s" % (name, crowded))
        return SetFormationResponse(True, "formation '%s' active" % name)

    def on_set_rotation(req):
        theta, why = config.requested_rotation(req.theta)
        if why is not None:
            rospy.logwarn('set_rotation refused: %s' % why)
            return SetRotationResponse(False, why)
        name, z, _ = current()
        select(name, z, theta)
        rospy.loginfo('formation rotated to %.4f rad (%.1f deg)' % (theta, math.degrees(theta)))
        return SetRotationResponse(True, 'rotation %.6f rad active' % theta)

    return (rospy.Service('~set_formation', SetFormation, on_set_formation),
            rospy.Service('~set_rotation', SetRotation, on_set_rotation))


def advertise_pause(hold, lock, positions):
    """Offers ~set_paused (std_srvs/SetBool: true holds every robot where it is, false lets
    equation (1) go on) and the latched ~paused (std_msgs/Bool) for a node whose pause.Hold is
    ``hold``, guarded by ``lock``; ``positions()`` (called under the lock) gives the robots'
    positions seen so far, key -> (x, y). Returns (service, publisher)."""
    pub = rospy.Publisher('~paused', Bool, queue_size=1, latch=True)
    pub.publish(Bool(False))

    def on_set_paused(req):
        with lock:
            was = hold.paused
            if req.data:
                hold.pause(positions())
            else:
                hold.resume()
        if was == req.data:
            return SetBoolResponse(True, 'already %s' % ('paused' if was else 'running'))
        pub.publish(Bool(req.data))
        if req.data:
            rospy.loginfo('paused (set_paused): every robot held where it is')
        else:
            rospy.loginfo('resumed (set_paused): the goals of equation (1) go on')
        return SetBoolResponse(True, 'paused: every robot held where it is' if req.data else 'resumed')

    return rospy.Service('~set_paused', SetBool, on_set_paused), pub


def status_message(now, frame_id, formation, theta, z, agents, error, started, reached_at, change,
                   waiting, silent, workspace=None):
    """The ~status of the formation node and of the coordinator (see FormationStatus.msg).
    ``started`` and ``reached_at`` are rospy.Time, or None for not yet: reached is reached_at
    given, and the shape error is NaN until started. ``workspace``: the arena, or None."""
    st = FormationStatus()
    st.header.stamp = now
    st.header.frame_id = frame_id
    st.formation, st.theta, st.change = formation, theta, change
    st.positions = [float(v) for v in np.asarray(z, float).ravel()]
    st.agents = list(agents)
    st.workspace = [] if workspace is None else [float(v) for v in workspace]
    st.shape_error = error if started is not None else math.nan
    if started is not None:
        st.started = started
    st.reached = reached_at is not None
    if st.reached:
        st.reached_at = reached_at
        st.reached_in = (reached_at - started).to_sec()
    else:
        st.reached_in = math.nan
    st.waiting = list(waiting)
    st.silent = list(silent)
    return st


def spin_ticks(tick, hz):
    """Calls ``tick()`` at ``hz`` of ROS time until shutdown, on first_turn_then_move's
    TickRate (rospy.Rate on wall time; no slip under simulated time). A jump of ROS time
    backwards is left to tick(), which sees the earlier time."""
    rate = TickRate(hz)
    while not rospy.is_shutdown():
        tick()
        try:
            rate.sleep()
        except rospy.ROSTimeMovedBackwardsException:
            continue
        except rospy.ROSInterruptException:
            break
