"""ROS-free control law of first_turn_then_move: turn in place, then drive to the goal."""
import math

from formation_common.params import positive_numbers, settings

TURN = 'turn'
DRIVE = 'drive'
STOP = 'stop'

# Defaults a TurtleBot 2 (Kobuki base) can follow: it is specified for at most 0.7 m/s and
# 180 deg/s, its gyro degrading above 110 deg/s (1.9 rad/s); 0.5 m/s and 1.5 rad/s stay below
# both with headroom for its acceleration limits.
DEFAULTS = dict(
    max_linear=0.5,        # m/s
    max_angular=1.5,       # rad/s
    linear_gain=3.0,       # 1/s: v = linear_gain * distance (then capped)
    angular_gain=4.0,      # 1/s: w = angular_gain * heading error (then capped)
    angle_tolerance=0.05,  # rad: TURN -> DRIVE below this heading error
    reorient_angle=0.35,   # rad: DRIVE -> TURN above this heading error (hysteresis)
    goal_tolerance=0.01,   # m: -> STOP within this distance
    goal_margin=0.005,     # m: STOP -> TURN only beyond goal_tolerance + goal_margin
)


def clamp(value, limit):
    """Clamp ``value`` to [-limit, limit]; a NaN becomes 0 (never a command nobody can follow)."""
    if not value == value:
        return 0.0
    return max(-limit, min(limit, value))


def angle_diff(a, b):
    """Return a - b wrapped into [-pi, pi]."""
    return math.atan2(math.sin(a - b), math.cos(a - b))


def heading_error(x, y, yaw, goal_x, goal_y):
    """Angle (rad, [-pi, pi]) the robot must turn to face the goal; 0 when it is on the goal."""
    dx, dy = goal_x - x, goal_y - y
    if dx == 0.0 and dy == 0.0:
        return 0.0
    return angle_diff(math.atan2(dy, dx), yaw)


def min_time_to_goal(x, y, yaw, goal_x, goal_y, max_linear, max_angular):
    """Lower bound (s) on the time to reach the goal: turn at max_angular, then drive at max_linear.

    No controller that respects the caps can be faster along the turn-then-drive path.
    """
    dist = math.hypot(goal_x - x, goal_y - y)
    if dist == 0.0:
        return 0.0
    return abs(heading_error(x, y, yaw, goal_x, goal_y)) / max_angular + dist / max_linear


def validate_params(params):
    """Return a list of (name, reason) for every bad entry of a controller parameter dict."""
    problems = positive_numbers({name: params.get(name, default) for name, default in DEFAULTS.items()},
                                or_zero=('goal_margin',))
    if not problems:
        p = dict(DEFAULTS, **params)
        if p['reorient_angle'] <= p['angle_tolerance']:
            problems.append(('reorient_angle', 'must be larger than angle_tolerance (%r), got %r'
                             % (p['angle_tolerance'], p['reorient_angle'])))
        if p['reorient_angle'] >= math.pi:
            problems.append(('reorient_angle', 'must be below pi, got %r' % p['reorient_angle']))
    return problems


class FirstTurnThenMove(object):
    """Turn-then-drive controller with hysteresis; holds only its mode between steps.

    Modes (``mode`` is None before the first step and after reset()): TURN (v = 0, rotate towards the goal), DRIVE (forward, speed proportional to the
    distance, heading corrected on the way), STOP (zero command). Switches:
      TURN  -> DRIVE when |heading error| < angle_tolerance
      DRIVE -> TURN  when |heading error| > reorient_angle   (larger: no chattering)
      TURN/DRIVE -> STOP when distance <= goal_tolerance
      STOP  -> TURN  when distance > goal_tolerance + goal_margin (a goal that moved)
    """

    def __init__(self, **params):
        for name, value in settings(params, DEFAULTS, validate_params).items():
            setattr(self, name, value)
        self.mode = None
        self.switches = 0

    def reset(self):
        """Forget the mode (e.g. after stale data): the next step decides afresh."""
        self.mode = None

    def _set_mode(self, mode):
        if mode != self.mode:
            self.mode = mode
            self.switches += 1

    def step(self, x, y, yaw, goal_x, goal_y):
        """Return the command (v, w) for the current pose and goal; updates the mode.

        |v| <= max_linear and |w| <= max_angular for any input; a non-finite input (or one
        whose differences overflow) gives (0, 0) and leaves the mode unchanged.
        """
        try:
            vals = [float(x), float(y), float(yaw), float(goal_x), float(goal_y)]
        except (TypeError, ValueError):
            return 0.0, 0.0
        if not all(math.isfinite(val) for val in vals):
            return 0.0, 0.0
        x, y, yaw, goal_x, goal_y = vals
        dx, dy = goal_x - x, goal_y - y
        dist = math.hypot(dx, dy)
        if not math.isfinite(dist):
            # Differences of huge finite coordinates overflow: no meaningful command.
            return 0.0, 0.0
        err = heading_error(x, y, yaw, goal_x, goal_y)

        if self.mode is None:
            # No history: only the tolerance matters (the margin is hysteresis after a stop).
            self.mode = TURN if dist > self.goal_tolerance else STOP
        elif self.mode == STOP:
            if dist > self.goal_tolerance + self.goal_margin:
                self._set_mode(TURN)
        elif dist <= self.goal_tolerance:
            self._set_mode(STOP)
        if self.mode == TURN and abs(err) < self.angle_tolerance:
            self._set_mode(DRIVE)
        elif self.mode == DRIVE and abs(err) > self.reorient_angle:
            self._set_mode(TURN)

        if self.mode == STOP:
            return 0.0, 0.0
        w = clamp(self.angular_gain * err, self.max_angular)
        if self.mode == TURN:
            return 0.0, w
        # cos(err) > 0 here (|err| <= reorient_angle < pi/2 by default), so the distance only
        # shrinks while driving; the factor also slows down while the heading is corrected.
        v = clamp(self.linear_gain * dist * max(0.0, math.cos(err)), self.max_linear)
        return max(0.0, v), w


