"""ROS-free closed-loop simulation of the controller on turtlesim's unicycle kinematics
(headless_turtlesim.kinematics.unicycle_step, the one definition of a turtle's step)."""
import math

from first_turn_then_move.control import FirstTurnThenMove
from headless_turtlesim.kinematics import DT, unicycle_step

COMMAND_DT = 0.05   # s, the node's default 20 Hz
SIM_DT = DT         # s, turtlesim's fixed step


def simulate(x, y, theta, goal_x, goal_y, controller=None, max_time=120.0,
             sim_dt=SIM_DT, command_dt=COMMAND_DT):
    """Run the loop until the controller stops (or max_time); return a result dict.

    The controller sees the pose at each command tick (every command_dt) and its command is
    held for the steps until the next tick, as with the real node and simulator. Keys:
    ``time`` (s at which the controller first reported STOP, None if never), ``pose``,
    ``distances`` (distance to the goal at every step), ``modes`` (mode at every tick),
    ``commands`` ((v, w) at every tick), ``switches``.
    """
    ctrl = controller or FirstTurnThenMove()
    t, next_cmd = 0.0, 0.0
    v = w = 0.0
    distances, modes, commands = [], [], []
    stop_time = None
    steps = int(round(max_time / sim_dt))
    for _ in range(steps):
        if t >= next_cmd - 1e-9:
            v, w = ctrl.step(x, y, theta, goal_x, goal_y)
            modes.append(ctrl.mode)
            commands.append((v, w))
            next_cmd += command_dt
            if ctrl.mode == 'stop':
                stop_time = t
                break
        x, y, theta = unicycle_step(x, y, theta, v, w, sim_dt)
        t += sim_dt
        distances.append(math.hypot(goal_x - x, goal_y - y))
    return dict(time=stop_time, pose=(x, y, theta), distances=distances, modes=modes,
                commands=commands, switches=ctrl.switches)
