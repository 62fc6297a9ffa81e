"""The scenario node: carries out one of the report's test series step by step on a running
system, publishes each step on /scenario/events and ends with a pass/fail summary.

Private parameters:
    ~series         1, 2 or 3 (required): see formation_stabilization.series.SERIES
    ~hold           seconds (ROS time) the shape error must stay under tolerance (1.0)
    ~step_timeout   seconds (ROS time) a step may take before the series fails (240.0)
    ~drive_distance metres the top-left turtle is driven away in series 2 (3.0)
    ~drive_speed    m/s of that drive (0.5)
    ~rotation       radians of series 3's rotation (pi/2, counter-clockwise)
    ~params_out     path (optional): the formation node's parameters are written there as YAML
                    at the start, beside a recorded bag, so a replay can configure a node as
                    the recording was
The formation node's parameters (/formation_stabilization/...) give the agents, formations and
tolerance. Events are std_msgs/String holding JSON: {"series", "step", "kind": start|done|summary,
"what", "t", ...}; the summary has "ok". The result is also left in ~result ("pass"/"fail").
"""
import json
import math
import sys
import time

import numpy as np
import rospy
import yaml
from geometry_msgs.msg import PoseStamped, Twist
from std_msgs.msg import Float64, String
from std_srvs.srv import SetBool

from formation_stabilization import algorithm
from formation_stabilization.series import SERIES, drive_away_target, top_left_slot
from formation_stabilization.srv import SetFormation, SetRotation

FS = '/formation_stabilization'


class StepFailed(Exception):
    pass


class Scenario:
    def __init__(self, series):
        self.series = series
        self.hold = float(rospy.get_param('~hold', 1.0))
        self.step_timeout = float(rospy.get_param('~step_timeout', 240.0))
        self.drive_distance = float(rospy.get_param('~drive_distance', 3.0))
        self.drive_speed = float(rospy.get_param('~drive_speed', 0.5))
        self.rotation = float(rospy.get_param('~rotation', math.pi / 2))
        self.agents = rospy.get_param(FS + '/agents')
        self.formations = {k: np.array(v, float) for k, v in rospy.get_param(FS + '/formations').items()}
        self.tolerance = float(rospy.get_param(FS + '/reached_tolerance', 0.1))
        self.theta = float(rospy.get_param(FS + '/theta', 0.0))
        self.error = None
        self.positions = {}
        self.headings = {}
        self.step = 0
        self.results = []
        self.events = rospy.Publisher('/scenario/events', String, queue_size=10, latch=True)
        rospy.Subscriber(FS + '/shape_error', Float64, self._on_error, queue_size=1)
        for name in self.agents:
            rospy.Subscriber('/%s/robot_pose' % name, PoseStamped, self._on_pose, name, queue_size=1)
        rospy.wait_for_service(FS + '/set_formation', timeout=60)
        self.set_formation = rospy.ServiceProxy(FS + '/set_formation', SetFormation)
        self.set_rotation = rospy.ServiceProxy(FS + '/set_rotation', SetRotation)

    def _on_error(self, msg):
        self.error = msg.data

    def _on_pose(self, msg, name):
        q = msg.pose.orientation
        self.positions[name] = np.array([msg.pose.position.x, msg.pose.position.y])
        self.headings[name] = 2.0 * math.atan2(q.z, q.w)

    # --- events and waiting -----------------------------------------------------------------
    def emit(self, kind, what, **extra):
        ev = dict(series=self.series, step=self.step, kind=kind, what=what, t=round(rospy.get_time(), 3), **extra)
        self.events.publish(String(json.dumps(ev, sort_keys=True)))
        log = rospy.loginfo if kind != 'summary' or ev.get('ok') else rospy.logerr
        log('series %d step %d %s: %s%s' % (self.series, self.step, kind, what,
                                             ''.join(' %s=%s' % kv for kv in sorted(extra.items()))))

    def sleep(self, seconds):
        """ROS-time sleep that gives up when the node shuts down."""
        end = rospy.get_time() + seconds
        while not rospy.is_shutdown() and rospy.get_time() < end:
            time.sleep(0.002)

    def wait_reached(self, what):
        """Waits until the shape error stays under tolerance for ~hold seconds (ROS time)."""
        self.step += 1
        self.emit('start', 'wait until ' + what)
        t0 = rospy.get_time()
        self.error = None
        below = None
        while not rospy.is_shutdown():
            now = rospy.get_time()
            if now - t0 > self.step_timeout:
                raise StepFailed('%s not reached within %.0f s (shape error %s)' % (what, self.step_timeout, self.error))
            if self.error is not None and self.error < self.tolerance:
                below = below if below is not None else now
                if now - below >= self.hold:
                    took = below - t0
                    self.emit('done', what, took=round(took, 2), shape_error=round(self.error, 4))
                    self.results.append((what, took))
                    return took
            else:
                below = None
            time.sleep(0.002)
        raise StepFailed('shut down while waiting for ' + what)

    def call(self, what, fn, **req):
        """Calls a service as one step; the event carries the request, so that a replay can
        re-enact it on a live formation node."""
        self.step += 1
        self.emit('start', what, action=dict(service=fn.resolved_name, request=req))
        r = fn(**req)
        if not r.success:
            raise StepFailed('%s refused: %s' % (what, r.message))
        self.emit('done', what)

    # --- the series ---------------------------------------------------------------------------
    def run(self):
        first = SERIES[self.series][1]
        rospy.loginfo('series %d: %s' % (self.series, SERIES[self.series][0]))
        self.wait_reached('%s formation' % first)
        if self.series == 1:
            self.call('switch to the line formation', self.set_formation, name='line', positions=[])
            self.wait_reached('line formation')
        elif self.series == 2:
            self.drive_away()
        elif self.series == 3:
            self.call('rotate the formation %.0f degrees counter-clockwise' % math.degrees(self.rotation),
                      self.set_rotation, theta=self.theta + self.rotation)
            self.wait_reached('rotated line formation')

    def drive_away(self):
        z = self.formations['square']
        name = self.agents[top_left_slot(z, algorithm.rotation_2d(self.theta))]
        enable = rospy.ServiceProxy('/%s/first_turn_then_move/set_enabled' % name, SetBool)
        enable.wait_for_service(timeout=30)
        cmd = rospy.Publisher('/%s/cmd_vel' % name, Twist, queue_size=1)
        centroid = np.mean([self.positions[a] for a in self.agents], axis=0)
        start = self.positions[name].copy()
        target = drive_away_target(start, centroid, self.drive_distance)
        self.call('pause the controller of %s (top-left slot)' % name, enable, data=False)
        self.step += 1
        self.emit('start', 'drive %s away to (%.2f, %.2f)' % (name, target[0], target[1]), agent=name)
        self._drive_to(cmd, name, target)
        moved = float(np.hypot(*(self.positions[name] - start)))
        self.emit('done', 'drove %s %.2f m away' % (name, moved), agent=name, moved=round(moved, 3))
        if moved < 0.5 * self.drive_distance:
            raise StepFailed('%s moved only %.2f m' % (name, moved))
        parked = self.positions[name].copy()
        self.wait_reached('square kept around the driven %s' % name)
        drift = float(np.hypot(*(self.positions[name] - parked)))
        if drift > 0.05:
            raise StepFailed('%s drifted %.3f m while its controller was paused' % (name, drift))
        self.call('release %s' % name, enable, data=True)
        self.wait_reached('square held by all four after the release')

    def _drive_to(self, cmd, name, target):
        """Like a person with a joystick: turn toward the target, then drive straight to it."""
        t0 = rospy.get_time()
        while not rospy.is_shutdown():
            if rospy.get_time() - t0 > self.step_timeout:
                raise StepFailed('driving %s timed out' % name)
            p, yaw = self.positions[name], self.headings[name]
            d = target - p
            dist = float(np.hypot(*d))
            err = math.atan2(math.sin(math.atan2(d[1], d[0]) - yaw), math.cos(math.atan2(d[1], d[0]) - yaw))
            tw = Twist()
            if dist < 0.05:
                cmd.publish(tw)
                return
            tw.angular.z = max(-1.5, min(1.5, 3.0 * err))
            if abs(err) < 0.1:
                tw.linear.x = min(self.drive_speed, dist)
            cmd.publish(tw)
            self.sleep(0.05)


def main():
    """Runs one series, publishes the summary, exits 0 on pass and 1 on fail."""
    rospy.init_node('scenario')
    series = rospy.get_param('~series', None)
    if series not in SERIES:
        rospy.logfatal('scenario: ~series must be one of %s, got %r' % (sorted(SERIES), series))
        sys.exit(2)
    while not rospy.is_shutdown() and rospy.get_time() == 0.0:  # simulated time not started yet
        time.sleep(0.05)
    sc = Scenario(series)
    out = rospy.get_param('~params_out', '')
    if out:
        with open(out, 'w') as f:
            yaml.safe_dump(rospy.get_param(FS), f, default_flow_style=None)
    ok, why = True, 'all steps done'
    try:
        sc.run()
    except (StepFailed, rospy.ROSException, rospy.ServiceException) as e:
        ok, why = False, str(e)
    if rospy.is_shutdown():
        return
    sc.step += 1
    sc.emit('summary', ('PASS: ' if ok else 'FAIL: ') + why, ok=ok,
            steps=[dict(what=w, took=round(t, 2)) for w, t in sc.results])
    rospy.set_param('~result', 'pass' if ok else 'fail')
    time.sleep(1.0)  # let the recorder take the summary before roslaunch stops
    sys.exit(0 if ok else 1)
