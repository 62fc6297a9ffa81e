"""Safety barrier certificates for teams of unicycle robots (Wang, Ames, Egerstedt 2017): the
maths in plain Python (unicycle, barriers, qp, deadlock, central) and the safety_filter node.
Needs no formation code and no simulator: any multi-robot ROS 1 project can use it."""
from formation_safety.barriers import Barriers, closest_approach
from formation_safety.central import Result, SafetyFilter
from formation_safety.deadlock import ESCAPE_CLEAR, Blocked, held_still
from formation_safety.defaults import DEFAULTS, validate
from formation_safety.unicycle import look_ahead_points, to_point_velocity, to_unicycle

__all__ = ['Barriers', 'closest_approach', 'Result', 'SafetyFilter', 'ESCAPE_CLEAR', 'Blocked', 'held_still',
           'DEFAULTS', 'validate', 'look_ahead_points', 'to_point_velocity', 'to_unicycle']
