"""The spawn_agents node: puts every configured agent into the simulator at a seeded random pose,
and puts them back if the simulator restarts.

It works with any turtlesim-compatible simulator (headless_turtlesim or the real turtlesim): it
moves turtlesim's default ``turtle1`` where agent turtle1 belongs (or removes it when no agent
has that name) and calls ``spawn`` for every other agent. With ``~watch`` it then watches the
agents' robot_pose (pose_conv's output, not the simulator's own pose topic: under simulated time
the simulator publishes every step synchronously, and each subscriber of its pose topics slows
every step): when one agent's has not arrived for ``~restart_after`` wall seconds while the simulator
offers ``spawn`` again (a respawned simulator has none of them but turtle1), it spawns them
again where they last were; when agent turtle1 reports turtlesim's default pose (the centre,
heading 0: a respawned simulator's own turtle1), it moves it back where it last was. A spawn
that fails (a name the simulator refuses, say) is fatal:
with required="true" in the launch file the whole launch stops with the reason.

Private parameters:
    ~agents          list of names (default: those of the formation node's latched ~status)
    ~seed            int, random seed of the spawn poses (0)
    ~margin          float, distance kept from the walls, m (1.0)
    ~min_separation  float, minimum distance between two spawned turtles, m (1.0)
    ~service_timeout float, wall seconds to wait for the simulator's services and the formation
                     node's status (30.0)
    ~watch           bool, after spawning, watch for a simulator restart (true). It takes every
                     agent's robot_pose at full rate (to know where each was): formation.launch
                     sets it only with respawn:=true, as without respawn a simulator that dies
                     stops the whole launch, and at 50 turtles those subscriptions cost 14 % of
                     the CPU of a simulated step
    ~restart_after   float, wall seconds without any agent's pose that mean a restart (2.0)
    ~wait_for_nodes  float, wall seconds to wait, before spawning, until every agent's pose has a
                     subscriber (or, robot_nodes fed from /team_poses, a subscriber of that
                     publishes its robot_pose) and its cmd_vel a publisher (its pose_conv and
                     controller are up), so that all robots start together however fast
                     simulated time runs (30.0)
"""
import sys
import threading
import time

import rospy
from geometry_msgs.msg import PoseStamped
from turtlesim.msg import Pose
from turtlesim.srv import Kill, SetPen, Spawn, TeleportAbsolute

from formation_common.geometry import quaternion_yaw
from formation_common import params
from formation_testbed.placement import spawn_poses
from formation_common.status import configured_agents
from headless_turtlesim.kinematics import CENTER

# turtlesim's own turtle1 starts here (turtlesim and headless_turtlesim alike); our turtle1 is
# put elsewhere, and in float32 it is never driven back onto exactly this pose.
DEFAULT_POSE = (CENTER, CENTER, 0.0)
DEFAULT_POSE_TOL = 1e-5


def at_default_pose(x, y, theta):
    """True for turtlesim's default pose of its own turtle1."""
    return all(abs(v - d) < DEFAULT_POSE_TOL for v, d in zip((x, y, theta), DEFAULT_POSE))


def fatal(msg):
    rospy.logfatal('spawn_agents: ' + msg)
    sys.exit(1)


class Spawner:
    def __init__(self, agents, poses, timeout, watch=True):
        self.agents = agents
        self.last = dict(zip(agents, poses))     # name -> (x, y, theta), updated from poses
        self.seen = dict.fromkeys(agents, time.monotonic())   # wall time of each agent's last pose
        self.lock = threading.Lock()
        self.timeout = timeout
        self.tracking = False   # poses count only once our agents are in (not turtlesim's default turtle1)
        self.displaced = False  # agent turtle1 reported turtlesim's default pose: a new simulator's own
        if watch:
            for name in agents:
                rospy.Subscriber('%s/robot_pose' % name, PoseStamped, self._on_pose, name, queue_size=1)

    def _on_pose(self, stamped, name):
        if not self.tracking:
            return
        p, q = stamped.pose.position, stamped.pose.orientation
        yaw = quaternion_yaw(q.x, q.y, q.z, q.w)
        if yaw is None:
            return
        msg = Pose(x=p.x, y=p.y, theta=yaw)
        with self.lock:
            self.seen[name] = time.monotonic()
            if name == 'turtle1' and at_default_pose(msg.x, msg.y, msg.theta):
                # A restarted simulator's own turtle1, not where ours was: keep our last pose,
                # for watch() to move it back there.
                self.displaced = True
                return
            self.last[name] = (msg.x, msg.y, msg.theta)

    def spawn(self, names, strict):
        """Spawns ``names`` at their last poses. ``strict``: a refusal is fatal (start-up)."""
        try:
            rospy.wait_for_service('spawn', timeout=self.timeout)
            rospy.wait_for_service('kill', timeout=self.timeout)
        except rospy.ROSException:
            fatal('no simulator: services spawn and kill not offered within %.0f s' % self.timeout)
        spawn, kill = rospy.ServiceProxy('spawn', Spawn), rospy.ServiceProxy('kill', Kill)
        names = list(names)
        if 'turtle1' in names and self._move_default_turtle():
            names.remove('turtle1')
            with self.lock:
                self.displaced = False
        elif 'turtle1' not in self.agents:
            try:
                kill('turtle1')   # turtlesim's default turtle (absent when told ~spawn or ~random_spawn)
            except rospy.ServiceException:
                pass
        with self.lock:
            poses = [self.last[a] for a in names]
        spawned = []
        for name, (x, y, theta) in zip(names, poses):
            try:
                spawn(x, y, theta, name)
            except rospy.ServiceException as e:
                if strict:
                    fatal('the simulator refused to spawn agent %r of the configuration: %s' % (name, e))
                rospy.logerr('spawn_agents: could not spawn %s again: %s' % (name, e))
                continue
            # the simulator logs every spawn with its pose: one summary line here
            rospy.logdebug('spawned %s at x=%.3f y=%.3f theta=%.3f' % (name, x, y, theta))
            spawned.append(name)
        if spawned:
            rospy.loginfo('spawn_agents: spawned %d agent%s%s' % (
                len(spawned), '' if len(spawned) == 1 else 's',
                ' (%s)' % ', '.join(spawned) if len(spawned) <= 8 else ''))
        with self.lock:
            now = time.monotonic()
            self.seen.update((a, now) for a in names)
            self.tracking = True

    def _move_default_turtle(self):
        """turtlesim's default turtle1 is one of our agents: teleport it (pen up, so no line is
        drawn) instead of killing and spawning it again, which would make a subscriber such as
        rosbag record, connected to the first /turtle1/pose, miss the second one. False when
        there is no turtle1 to move."""
        try:
            rospy.wait_for_service('turtle1/teleport_absolute', timeout=1.0)
            pen = rospy.ServiceProxy('turtle1/set_pen', SetPen)
            pen(0, 0, 0, 0, 1)
            x, y, theta = self.last['turtle1']
            rospy.ServiceProxy('turtle1/teleport_absolute', TeleportAbsolute)(x, y, theta)
            pen(179, 184, 255, 3, 0)   # turtlesim's default pen
        except (rospy.ROSException, rospy.ServiceException):
            return False
        rospy.loginfo('moved turtle1 to x=%.3f y=%.3f theta=%.3f' % (x, y, theta))
        return True

    def watch(self, restart_after):
        """Spawns agents again when the simulator came back without them."""
        while not rospy.is_shutdown():
            time.sleep(0.2)
            with self.lock:
                now = time.monotonic()
                silent = [a for a in self.agents if now - self.seen[a] >= restart_after]
                displaced = self.displaced
            if not silent and not displaced:
                continue
            try:
                rospy.wait_for_service('spawn', timeout=0.5)
            except rospy.ROSException:
                continue                  # no simulator (yet): nothing to do
            if silent:
                rospy.logwarn('spawn_agents: no pose from %s for %.1f s while the simulator is up (it restarted, '
                              'or they were killed): spawning them where they last were'
                              % (', '.join(silent), restart_after))
            if displaced and 'turtle1' not in silent:
                rospy.logwarn('spawn_agents: turtle1 is at turtlesim\'s default pose (the simulator restarted): '
                              'moving it back where it last was')
                silent.append('turtle1')
            self.spawn(silent, strict=False)


def pose_conv_up(agent, pubs, subs):
    """Whether ``agent``'s pose_conv is up, from the master's {topic: nodes} of publishers and
    subscribers: its pose topic has a subscriber, or (robot_nodes with ~pose_source team_poses)
    a node that subscribes /team_poses publishes the agent's robot pose."""
    if subs.get(rospy.resolve_name('%s/pose' % agent)):
        return True
    team = subs.get(rospy.resolve_name('/team_poses'), set())
    return any(team & pubs.get(rospy.resolve_name('%s/%s' % (agent, t)), set()) for t in ('robot_pose', 'robot_pose_sent'))


def wait_for_nodes(agents, timeout):
    """Waits until every agent's robot-side nodes are up (see ~wait_for_nodes)."""
    import rosgraph
    master = rosgraph.Master(rospy.get_name())
    deadline = time.monotonic() + timeout
    missing = agents
    while not rospy.is_shutdown() and time.monotonic() < deadline:
        try:
            pubs, subs, _ = master.getSystemState()
        except Exception:   # master busy: ask again
            time.sleep(0.1)
            continue
        me = rospy.get_name()   # this node subscribes to the poses too: it does not count
        pubs = dict((t, set(n) - {me}) for t, n in pubs)
        subs = dict((t, set(n) - {me}) for t, n in subs)
        missing = [a for a in agents if not pose_conv_up(a, pubs, subs) or not pubs.get(rospy.resolve_name('%s/cmd_vel' % a))]
        if not missing:
            return
        time.sleep(0.1)
    rospy.logwarn('spawn_agents: after %.0f s no pose_conv or controller for %s: spawning anyway'
                  % (timeout, ', '.join(missing)))


def main():
    """Spawns the agents, then (~watch) watches for a simulator restart until shutdown."""
    rospy.init_node('spawn_agents')
    agents = configured_agents(float(rospy.get_param('~service_timeout', 30.0)))
    if not isinstance(agents, list) or not agents or not all(isinstance(a, str) for a in agents):
        fatal('~agents (or the formation node\'s status) must give a non-empty list of names, got %r' % (agents,))
    seed = rospy.get_param('~seed', 0)
    if not isinstance(seed, int) or isinstance(seed, bool):
        fatal('~seed must be an integer, got %r' % (seed,))
    poses = spawn_poses(len(agents), seed, margin=float(rospy.get_param('~margin', 1.0)),
                        min_separation=float(rospy.get_param('~min_separation', 1.0)))
    watch = rospy.get_param('~watch', True)
    why = params.boolean(watch)
    if why:
        fatal('~watch %s' % why)
    sp = Spawner(agents, poses, float(rospy.get_param('~service_timeout', 30.0)), watch)
    wait_for_nodes(agents, float(rospy.get_param('~wait_for_nodes', 30.0)))
    sp.spawn(agents, strict=True)
    if watch:
        sp.watch(float(rospy.get_param('~restart_after', 2.0)))
    else:
        rospy.spin()   # alive until shutdown: the node is required, its exit would end the launch
