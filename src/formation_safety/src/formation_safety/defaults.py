"""The safety filters' tuning: one place for every parameter's default and its check (the
nodes read the same names as private parameters). ROS-free."""
from formation_common.params import positive_numbers

DEFAULTS = dict(
    safety_distance=0.5,   # m, between centres
    look_ahead=0.1,        # m, l
    gamma=5.0,             # 1/s, class-K gain (gamma * 0.05 s command period = 0.25 <= 1)
    buffer=0.1,            # m, added to the point distance: turning within a step, pose and command lag
                           # (0.02 m let live 8-turtle runs on a loaded machine come 0.41 m close)
    wall_margin=0.25,      # m, centre to wall (half the default safety distance: a robot's radius)
    max_linear=0.5,        # m/s, first_turn_then_move's default cap
    max_angular=1.5,       # rad/s, idem
    bias=3.0,              # right turn per unit approach speed near a neighbour (0 = none)
    bias_range=0.3,        # m beyond Ds where the right bias starts
    escape_after=1.0,      # s a robot is held still while it wants to move before it backs away (0 = never)
    escape_time=1.0,       # s it then moves away from its nearest neighbour instead (unless given:
                           # escape_time(), 1.0 s at the default max_linear)
)

# the parameters that may be 0 (every other one must be > 0)
MAY_BE_ZERO = ('buffer', 'wall_margin', 'bias', 'bias_range', 'escape_after')


# m an escape backs a robot off at half its cap, unless ~escape_time is given: a robot's radius
# (half the default safety distance), 1.0 s at 0.5 m/s. A Burger's 0.2 m/s backed off only
# 0.1 m in a second, too little to untie four turtles knotted in series 3 (seed 134).
ESCAPE_DISTANCE = 0.25


def escape_time(given, values):
    """s an escape lasts: ``given['escape_time']`` when set, else the time to back off
    ESCAPE_DISTANCE at half the robot's cap (``values['max_linear']``)."""
    if given.get('escape_time') is not None:
        return float(given['escape_time'])
    return ESCAPE_DISTANCE / (0.5 * float(values['max_linear']))


def read_params(get):
    """The filter's tuning read with ``get(name, default)`` (a node's private parameters), each
    name once: every DEFAULTS entry with its default, but ``escape_time`` only when it is set
    (unset, the filter derives it from the caps: ``escape_time``). Unchecked: see ``validate``."""
    values = {name: get(name, default) for name, default in DEFAULTS.items() if name != 'escape_time'}
    given = get('escape_time', None)
    if given is not None:
        values['escape_time'] = given
    return values


def validate(params):
    """Return a list of (name, reason) for every bad filter parameter."""
    return positive_numbers({name: params.get(name, default) for name, default in DEFAULTS.items()},
                            or_zero=MAY_BE_ZERO)
