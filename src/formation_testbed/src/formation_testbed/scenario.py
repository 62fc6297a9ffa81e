"""The scenario node: carries out one of the report's test series step by step on a running
system, publishes each step on ~events and ends with a pass/fail summary.

Private parameters:
    ~series         1, 2 or 3 (required): see formation_testbed.series.SERIES
    ~step_timeout   seconds (ROS time) a step may take before the series fails (240.0), counted
                    from the step's start or, when later, from the formation's start (every
                    agent's pose in: a start-up under simulated time, with nothing driving the
                    simulator yet, can take minutes of simulated time on a loaded machine)
    ~start_timeout  wall seconds a step waits for the formation to start at all (120.0)
    ~drive_distance metres the top-left turtle is driven away in series 2 (3.0)
    ~drive_speed    m/s of that drive (0.5)
    ~params_out     path (optional): the formation node's parameters are written there as YAML
                    at the start, beside a recorded bag, so a replay can configure a node as
                    the recording was

Names (relative, so remappable): the formation node's `formation_stabilization/status`
(FormationStatus: the agents, the active formation and whether it is reached) and its
`set_formation`/`set_rotation` services; in series 2 `<agent>/robot_pose`, `<agent>/cmd_vel` and
`<agent>/first_turn_then_move/set_enabled` of the driven turtle. Publishes ~events
(formation_msgs/ScenarioEvent, latched) and exits 0 on pass, 1 on fail.
"""
import math
import sys
import threading
import time

import numpy as np
import rospy
import yaml
from geometry_msgs.msg import PoseStamped, Twist
from std_srvs.srv import SetBool

from formation_common.geometry import quaternion_yaw
from first_turn_then_move.control import STOP, FirstTurnThenMove
from formation_common.tick import TickRate
from formation_stabilization import algorithm
from formation_msgs.msg import FormationStatus, ScenarioEvent
from formation_testbed.series import SERIES, drive_away_target, top_left_slot
from formation_msgs.srv import SetFormation, SetRotation

FS = 'formation_stabilization'   # the formation node, relative to the scenario's namespace
HOLD = 1.0                       # s: as the formation node's 'reached' (node.HOLD)
DRIVE_RATE = 20.0                # Hz of the joystick-like drive in series 2
# the driven turtle at rest before it counts as parked: moved under REST_MOTION m in REST_TIME s
# simulated (REST_TIMEOUT s at most)
REST_MOTION, REST_TIME, REST_TIMEOUT = 0.002, 0.3, 3.0
KINDS = {'start': ScenarioEvent.START, 'done': ScenarioEvent.DONE, 'summary': ScenarioEvent.SUMMARY}


class StepFailed(Exception):
    pass


class Scenario:
    def __init__(self, series):
        self.series = series
        self.step_timeout = float(rospy.get_param('~step_timeout', 240.0))
        self.start_timeout = float(rospy.get_param('~start_timeout', 120.0))
        self.drive_distance = float(rospy.get_param('~drive_distance', 3.0))
        self.drive_speed = float(rospy.get_param('~drive_speed', 0.5))
        self.cond = threading.Condition()
        self.status = None
        self.poses = {}                  # agent -> (x, y, yaw)
        self.pose_wall = {}              # agent -> wall time (monotonic) of its latest robot_pose
        self.step = 0
        self.results = []
        self.events = rospy.Publisher('~events', ScenarioEvent, queue_size=10, latch=True)
        rospy.Subscriber(FS + '/status', FormationStatus, self._on_status, queue_size=5)
        rospy.wait_for_service(FS + '/set_formation', timeout=60)
        self.set_formation = rospy.ServiceProxy(FS + '/set_formation', SetFormation)
        self.set_rotation = rospy.ServiceProxy(FS + '/set_rotation', SetRotation)
        self.wait_for(lambda st: True, 'the formation node\'s status', timeout=60)
        self.agents = list(self.status.agents)
        for name in self.agents:
            rospy.Subscriber(name + '/robot_pose', PoseStamped, self._on_pose, name, queue_size=1)

    def _on_status(self, msg):
        with self.cond:
            self.status = msg
            self.cond.notify_all()

    def _on_pose(self, msg, name):
        q = msg.pose.orientation
        with self.cond:
            self.poses[name] = (msg.pose.position.x, msg.pose.position.y,
                                quaternion_yaw(q.x, q.y, q.z, q.w) or 0.0)
            self.pose_wall[name] = time.monotonic()
            self.cond.notify_all()

    def where(self, st):
        """What a failed step reports beside the shape error (the lock held): the agents the
        formation node holds silent or waits for, and each robot's latest pose with how long ago
        (wall s) it came, so that a timed-out step on a CI machine says which robot was stuck."""
        now, out = time.monotonic(), []
        if st.silent:
            out.append('silent: ' + ', '.join(st.silent))
        if st.waiting:
            out.append('waiting for: ' + ', '.join(st.waiting))
        for name in getattr(self, 'agents', ()):     # set once the first status is in
            p = self.poses.get(name)
            out.append('%s %s' % (name, 'no robot_pose' if p is None else '(%.2f, %.2f, %.2f) %.1f s ago'
                                  % (p[0], p[1], p[2], now - self.pose_wall[name])))
        return '; '.join(out)

    # --- events and waiting -----------------------------------------------------------------
    def emit(self, kind, what, ok=True, duration=0.0, agent='', service='', request=None, detail=''):
        ev = ScenarioEvent(series=self.series, step=self.step, kind=KINDS[kind], what=what, ok=ok,
                           duration=duration, agent=agent, service=service,
                           request=yaml.safe_dump(request, default_flow_style=True).strip() if request else '',
                           detail=detail)
        ev.header.stamp = rospy.Time.now()
        self.events.publish(ev)
        log = rospy.loginfo if kind != 'summary' or ok else rospy.logerr
        log('series %d step %d %s: %s%s' % (self.series, self.step, kind, what, (' (%s)' % detail) if detail else ''))

    def wait_for(self, ready, what, timeout=None):
        """Waits (on the status and pose callbacks, no polling) until ready(status) holds;
        StepFailed after ``timeout`` s of ROS time (step_timeout by default) from the wait's
        start or the formation's, the later, or after start_timeout wall s without any start."""
        timeout = self.step_timeout if timeout is None else timeout
        t0, w0 = rospy.get_time(), time.monotonic()
        with self.cond:
            while not rospy.is_shutdown():
                st = self.status
                if st is not None and ready(st):
                    return st
                started = st.started.to_sec() if st is not None else 0.0
                if started > 0 and rospy.get_time() - max(t0, started) > timeout:
                    raise StepFailed('%s not within %.0f s (shape error %s; %s)'
                                     % (what, timeout, round(st.shape_error, 4), self.where(st)))
                if started <= 0 and time.monotonic() - w0 > max(timeout, self.start_timeout):
                    raise StepFailed('%s: the formation did not start within %.0f wall s (%s)'
                                     % (what, max(timeout, self.start_timeout),
                                        'no status' if st is None else
                                        'waiting for ' + (', '.join(st.waiting) or 'its first update')))
                self.cond.wait(0.5)   # woken by every status; the timeout only re-checks shutdown
        raise StepFailed('shut down while waiting for ' + what)

    def wait_reached(self, what, formation, change=None, since=None):
        """One step: waits until the formation node reports ``formation`` reached — after the
        change counter reaches ``change`` (a switch asked for) or, with ``since`` (ROS time), a
        reached period that began after it (the formation was disturbed). Returns the seconds
        it took."""
        self.step += 1
        self.emit('start', 'wait until ' + what)
        t0 = rospy.get_time()

        def ready(st):
            if not st.reached or st.formation != formation or (change is not None and st.change < change):
                return False
            return since is None or st.reached_at.to_sec() >= since

        st = self.wait_for(ready, what)
        took = st.reached_in if since is None else st.reached_at.to_sec() - t0
        took = max(0.0, took)
        self.emit('done', what, duration=round(took, 2), detail='shape error %.4f m' % st.shape_error)
        self.results.append((what, took))
        return took

    def call(self, what, fn, **req):
        """Calls a service as one step; the event carries the request, so that a replay can
        re-enact it on a live formation node."""
        self.step += 1
        self.emit('start', what, service=fn.resolved_name, request=req)
        r = fn(**req)
        if not r.success:
            raise StepFailed('%s refused: %s' % (what, r.message))
        self.emit('done', what, service=fn.resolved_name, request=req)

    # --- the series ---------------------------------------------------------------------------
    def run(self):
        series = SERIES[self.series]
        rospy.loginfo('series %d: %s' % (self.series, series.description))
        self.wait_reached('%s formation' % series.first, series.first)
        change = self.status.change
        if self.series == 1:
            self.call('switch to the %s formation' % series.final, self.set_formation, name=series.final,
                      positions=[])
            self.wait_reached('%s formation' % series.final, series.final, change=change + 1)
        elif self.series == 2:
            self.drive_away()
        elif self.series == 3:
            self.call('rotate the formation %.0f degrees counter-clockwise' % math.degrees(series.rotation),
                      self.set_rotation, theta=series.final_theta(self.status.theta))
            self.wait_reached('rotated %s formation' % series.final, series.final, change=change + 1)

    def position(self, name):
        with self.cond:
            return np.array(self.poses[name][:2])

    def drive_away(self):
        st = self.status
        z = np.array(st.positions, float).reshape(len(self.agents), -1)
        name = self.agents[top_left_slot(z, algorithm.rotation_2d(st.theta))]
        enable = rospy.ServiceProxy(name + '/first_turn_then_move/set_enabled', SetBool)
        enable.wait_for_service(timeout=30)
        cmd = rospy.Publisher(name + '/cmd_vel', Twist, queue_size=1)
        self.wait_for(lambda _: all(a in self.poses for a in self.agents), 'every robot_pose', timeout=30)
        centroid = np.mean([self.position(a) for a in self.agents], axis=0)
        start = self.position(name)
        target = drive_away_target(start, centroid, self.drive_distance)
        self.call('pause the controller of %s (top-left slot)' % name, enable, data=False)
        self.step += 1
        self.emit('start', 'drive %s away to (%.2f, %.2f)' % (name, target[0], target[1]), agent=name)
        driven_at = rospy.get_time()
        self._drive_to(cmd, name, target)
        moved = float(np.hypot(*(self.position(name) - start)))
        self.emit('done', 'drove %s %.2f m away' % (name, moved), agent=name, detail='moved %.3f m' % moved)
        if moved < 0.5 * self.drive_distance:
            raise StepFailed('%s moved only %.2f m' % (name, moved))
        parked = self.position(name)
        # the person holds the stick at zero until the release: the turtle stays parked, and a
        # paced simulator is fed (a silent driver is waited for ~pace_timeout, 5 wall s here)
        holding = threading.Event()
        hold = threading.Thread(target=self._hold, args=(cmd, holding), daemon=True)
        hold.start()
        try:
            self.wait_reached('square kept around the driven %s' % name, 'square', since=driven_at)
        finally:
            holding.set()
            hold.join()
        drift = float(np.hypot(*(self.position(name) - parked)))
        if drift > 0.05:
            raise StepFailed('%s drifted %.3f m while its controller was paused' % (name, drift))
        self.call('release %s' % name, enable, data=True)
        released = rospy.get_time()
        self.step += 1
        what = 'square held by all four after the release'
        self.emit('start', 'wait until ' + what)
        st = self.wait_for(lambda s: s.reached and s.formation == 'square' and s.header.stamp.to_sec() >= released + HOLD,
                           what)
        self.emit('done', what, duration=round(st.header.stamp.to_sec() - released, 2),
                  detail='shape error %.4f m' % st.shape_error)
        self.results.append((what, st.header.stamp.to_sec() - released))

    @staticmethod
    def _hold(cmd, done):
        """Publishes a zero command at DRIVE_RATE until ``done`` is set."""
        rate = TickRate(DRIVE_RATE)
        while not (done.is_set() or rospy.is_shutdown()):
            cmd.publish(Twist())
            try:
                rate.sleep()
            except rospy.ROSInterruptException:
                return

    def _drive_to(self, cmd, name, target):
        """Like a person with a joystick: the controller's own turn-then-drive law
        (first_turn_then_move.control), capped at drive_speed, published at DRIVE_RATE."""
        law = FirstTurnThenMove(max_linear=self.drive_speed, goal_tolerance=0.05)
        t0 = rospy.get_time()
        rate = TickRate(DRIVE_RATE)     # the simulator keeps pace with this driver too
        while not rospy.is_shutdown():
            if rospy.get_time() - t0 > self.step_timeout:
                raise StepFailed('driving %s timed out' % name)
            with self.cond:
                x, y, yaw = self.poses[name]
            v, w = law.step(x, y, yaw, target[0], target[1])
            tw = Twist()
            tw.linear.x, tw.angular.z = v, w
            cmd.publish(tw)
            if law.mode == STOP:
                self._come_to_rest(cmd, name, rate)
                return
            rate.sleep()

    def _come_to_rest(self, cmd, name, rate):
        """The stick at zero until the turtle is at rest: a real base coasts on after its last
        command (its latency, its deceleration: a TurtleBot 2 from 0.5 m/s, some 0.2 m), and the
        parked position is where it comes to rest. At rest: moved under REST_MOTION m over
        REST_TIME s simulated; at most REST_TIMEOUT s."""
        t0 = rospy.get_time()
        since, ref = t0, self.position(name)
        while not rospy.is_shutdown():
            cmd.publish(Twist())
            rate.sleep()
            now, here = rospy.get_time(), self.position(name)
            if float(np.hypot(*(here - ref))) > REST_MOTION:
                since, ref = now, here
            elif now - since >= REST_TIME or now - t0 > REST_TIMEOUT:
                return


def main():
    """Runs one series, publishes the summary, exits 0 on pass and 1 on fail."""
    rospy.init_node('scenario')
    series = rospy.get_param('~series', None)
    if series not in SERIES:
        rospy.logfatal('scenario: ~series must be one of %s, got %r' % (sorted(SERIES), series))
        sys.exit(2)
    try:
        sc = Scenario(series)
    except (StepFailed, rospy.ROSException) as e:
        rospy.logfatal('scenario: no formation node to drive: %s' % e)
        sys.exit(1)
    out = rospy.get_param('~params_out', '')
    if out:
        with open(out, 'w') as f:
            yaml.safe_dump(rospy.get_param(FS), f, default_flow_style=None)
    ok, why = True, 'all steps done'
    start = rospy.get_time()
    try:
        sc.run()
    except (StepFailed, rospy.ROSException, rospy.ServiceException) as e:
        ok, why = False, str(e)
    if rospy.is_shutdown():
        return
    sc.step += 1
    sc.emit('summary', ('PASS: ' if ok else 'FAIL: ') + why, ok=ok, duration=round(rospy.get_time() - start, 2),
            detail='; '.join('%s: %.2f s' % r for r in sc.results))
    time.sleep(1.0)  # wall time: let the recorder take the summary before roslaunch stops
    sys.exit(0 if ok else 1)
