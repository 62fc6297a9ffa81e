#!/usr/bin/env python3
"""A mutation check you can rerun (`make mutate`): deliberate bugs, one at a time, each against
the tests that should catch it.

Every entry of MUTANTS names a file (relative to the workspace), an exact piece of its source
(``old``, which must occur exactly once) and what replaces it (``new``), and the tests that should
fail with it: pytest node ids or files, or ``rostest:PKG FILE.test ARGS`` for the few bugs only a
running ROS graph shows. For each mutant the file is rewritten, its tests run (pytest -x, a
timeout per mutant), and the original is written back (in a ``finally``, on SIGINT and SIGTERM
too). The result of each: KILLED (a test failed: the bug is caught), SURVIVED (every test passed:
a gap in the tests, or an equivalent mutant), BROKEN (``old`` is not in the file exactly once:
the list is out of date). Exit 1 when any survived or is broken.

It runs against the working tree: devel/ only points at the packages' source directories for
Python (catkin_python_setup), so a mutated .py is what the tests import, with no rebuild. No
.pyc is written (PYTHONDONTWRITEBYTECODE), so none of a mutant can outlive it. It refuses to
start when a target file has uncommitted changes (--allow-dirty to go on anyway), so that
whatever happens `git checkout -- FILE` gives the original back.

First, unless --no-baseline, every test named runs once on the unmutated tree: a test that
fails there would "kill" every mutant and prove nothing.

    tools/mutate.py                      # every mutant (from make mutate: built and sourced)
    tools/mutate.py --list
    tools/mutate.py --only ctl_no_linear_cap lossy_drops_nothing --json out/mutate.json
"""
import argparse
import atexit
import datetime
import json
import os
import re
import signal
import subprocess
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import check_test_results  # noqa: E402  (tools/, beside this file)

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
PY = '/usr/bin/python3'
PYTEST = [PY, '-m', 'pytest', '-x', '-q', '-p', 'no:cacheprovider']
TIMEOUT = 300.0           # s per mutant's tests (a mutant that hangs them counts as killed)
ROSTEST_TIMEOUT = 400.0   # s per mutant run by a rostest
RESULTS = os.path.join(ROOT, 'build', 'mutate_results')   # the rostests' XML (not make test's)

ALG = 'src/formation_stabilization/src/formation_stabilization/algorithm.py'
DIST = 'src/formation_stabilization/src/formation_stabilization/distributed.py'
MON = 'src/formation_stabilization/src/formation_stabilization/monitor.py'
NODE = 'src/formation_stabilization/src/formation_stabilization/node.py'
CONF = 'src/formation_stabilization/src/formation_stabilization/config.py'
BAR = 'src/formation_safety/src/formation_safety/barriers.py'
DEC = 'src/formation_safety/src/formation_safety/decentralized.py'
CEN = 'src/formation_safety/src/formation_safety/central.py'
CTL = 'src/first_turn_then_move/src/first_turn_then_move/control.py'
FRESH = 'src/first_turn_then_move/src/first_turn_then_move/freshness.py'
CONV = 'src/pose_conv/src/pose_conv/conversion.py'
GEOM = 'src/formation_common/src/formation_common/geometry.py'
PARAMS = 'src/formation_common/src/formation_common/params.py'
LOSSY = 'src/formation_testbed/src/formation_testbed/lossy_link.py'
KIN = 'src/headless_turtlesim/headless_turtlesim/src/headless_turtlesim/kinematics.py'
REPLAY = 'rosbag_tests/test/replay_check.py'

T_ALG = 'src/formation_stabilization/test/unit/test_algorithm.py'
T_DIST = 'src/formation_stabilization/test/unit/test_distributed.py'
T_CONF = 'src/formation_stabilization/test/unit/test_config.py'
T_SAFE = 'src/formation_safety/test/unit/test_safety.py'
T_DEC = 'src/formation_safety/test/unit/test_decentralized.py'
T_CTL = 'src/first_turn_then_move/test/unit/test_control.py'
T_FRESH = 'src/first_turn_then_move/test/unit/test_freshness.py'
T_CONV = 'src/pose_conv/test/unit/test_conversion.py'
T_GEOM = 'src/formation_common/test/unit/test_geometry.py'
T_PARAMS = 'src/formation_common/test/unit/test_common_params.py'
T_TESTBED = 'src/formation_testbed/test/unit/test_testbed.py'
T_KIN = 'src/headless_turtlesim/headless_turtlesim/test/unit/test_kinematics.py'


def mutant(name, file, old, new, tests, why):
    return dict(name=name, file=file, old=old, new=new, tests=list(tests), why=why)


MUTANTS = [
    # --- the formation law (equations 1 and 2) ---------------------------------------------
    mutant('alg_h_off_2pct', ALG,
           'scale = np.divide(h, d, out=np.zeros_like(d), where=~anchored)',
           'scale = np.divide(1.02 * h, d, out=np.zeros_like(d), where=~anchored)',
           [T_ALG], 'equation (1) with h 2 % too large in the neighbours\' term'),
    mutant('alg_rotation_clockwise', ALG,
           'return np.array([[c, -s], [s, c]])',
           'return np.array([[c, s], [-s, c]])',
           [T_ALG], 'R turns clockwise: the formation is rotated the wrong way'),
    mutant('alg_b_drops_degree', ALG,
           'return out_degrees(a)[:, None] * z - a @ z',
           'return z - a @ z',
           [T_ALG], 'b = Z* - A Z*: D_out taken as I (right only for unit row sums)'),
    mutant('alg_agent_weight_ignored', ALG,
           's += w * np.asarray(relative[j], dtype=float)',
           's += np.asarray(relative[j], dtype=float)',
           [T_DIST], 'the distributed agent ignores its weights a_ij (sums relative positions)'),
    mutant('alg_agent_b_sign', ALG,
           'b += w * (z_i - np.asarray(z_neighbours[j], dtype=float))',
           'b += w * (np.asarray(z_neighbours[j], dtype=float) - z_i)',
           [T_DIST], 'the agent\'s row of b with the wrong sign (the shape mirrored)'),
    mutant('alg_anchor_moves', ALG,
           '        new[anchored] = p[anchored]\n',
           '        pass\n',
           [T_ALG], 'an agent with no neighbours is not held: (1 - h) p, it drifts to the origin'),
    # --- stale poses ------------------------------------------------------------------------
    mutant('agent_accepts_stale_pose', DIST,
           'return self.latest.silent(self.sensed, now, wall)',
           'return self.latest.silent(self.sensed, -now, wall)',
           [T_DIST], 'formation_agent: the age taken backwards, so no pose is ever stale'),
    mutant('monitor_accepts_stale_pose', MON,
           'self.latest.silent(range(len(self.agents)), now, wall)',
           'self.latest.silent(range(len(self.agents)), -now, wall)',
           [T_DIST], 'the coordinator\'s monitor never finds an agent silent'),
    mutant('node_accepts_stale_pose', NODE,
           'self.latest.silent(range(self.cfg.n), now.to_sec(), time.monotonic())',
           'self.latest.silent(range(self.cfg.n), -now.to_sec(), time.monotonic())',
           ['rostest:formation_stabilization faults.test'],
           'the central formation node keeps publishing goals from a silent agent\'s last pose'),
    mutant('node_silent_on_ros_time_only', NODE,
           'last = self.latest.note(i, stamp, time.monotonic())',
           "last = self.latest.note(i, stamp, float('-inf'))",
           ['rostest:formation_stabilization fast_clock.test'],
           'the central formation node counts a pose stale in ROS time as silence: poses lagging a '
           'free-running simulated clock stop the goals (the turtle1 stall at 50 and 100 turtles)'),
    mutant('node_batch_takes_message_stamp', 'src/formation_stabilization/src/formation_stabilization/node_common.py',
           'take(i, p.x, p.y, msg.header.frame_id, t)',
           'take(i, p.x, p.y, msg.header.frame_id, msg.header.stamp)',
           ['rostest:formation_stabilization faults.test batch:=true'],
           'the formation node reading every robot_pose from one /robot_poses dates each robot by the '
           'message, not by its own pose: an old pose in a fresh message looks fresh'),
    mutant('batch_first_robot_only', 'src/formation_bringup/src/formation_bringup/robot_nodes.py',
           'self.batch.publish(robot_poses(done, ',
           'self.batch.publish(robot_poses(done[:1], ',
           ['src/formation_bringup/test/unit/test_team_pose_feed.py'],
           'robot_nodes\' /robot_poses carries one robot of the period: the formation node and the '
           'emergency stop wait for, or trip on, the others'),
    mutant('estop_batch_ignored', 'src/formation_safety/src/formation_safety/estop_node.py',
           '                if agent in self.agents:\n',
           '                if agent not in self.agents:\n',
           ['rostest:formation_bringup estop.test one_process:=true'],
           'the emergency stop reading /robot_poses (one_process:=true) never sees a robot: once the '
           'formation starts it stops every robot as silent'),
    mutant('moves_after_shutdown', 'src/formation_common/src/formation_common/estop.py',
           '    return listener.active or rospy.core.is_shutdown_requested()',
           '    return listener.active',
           ['src/formation_common/test/unit/test_estop_halted.py',
            'src/first_turn_then_move/test/unit/test_shutdown_zero.py'],
           'a robot\'s last layer (controller, robot filter, central filter) with a tick in flight when the '
           'shutdown hook sent its zero sends its motion after it: the base drives on it until its timeout'),
    mutant('event_tick_before_poses', 'src/formation_bringup/src/formation_bringup/robot_nodes.py',
           '        done = []\n        for name, p, t in zip(msg.names, msg.poses, msg.stamps):',
           '        self.ticks and self.ticks.on_message(msg.header.stamp)\n'
           '        done = []\n        for name, p, t in zip(msg.names, msg.poses, msg.stamps):',
           ['src/formation_bringup/test/unit/test_team_pose_feed.py'],
           'robot_nodes ticking on /team_poses (one_process:=true) ticks before it converts the message\'s '
           'poses: each round drives on the last period\'s poses, the race the event ticks removed'),
    mutant('pipeline_gap_long', 'src/headless_turtlesim/headless_turtlesim/src/headless_turtlesim/pacing.py',
           '        self.gap = max(1, int(math.floor(pace / dt + 1e-9)))',
           '        self.gap = max(1, int(math.floor(pace / dt + 1e-9))) + 1',
           ['src/headless_turtlesim/headless_turtlesim/test/unit/test_pacing.py'],
           'a pipelined command allows one step too many: the simulator can pass the step the next '
           'tick\'s commands act in before they come, and they act late, at another step at each speed'),
    mutant('pipelined_acts_on_arrival', 'src/headless_turtlesim/headless_turtlesim/src/headless_turtlesim/turtle.py',
           '        if tick is not None and world.pipeline is not None:',
           '        if tick is not None and world.pipeline is None:',
           ['rostest:headless_turtlesim pipelined.test'],
           'with ~pipelined the simulator still applies each command at the step it comes: the step '
           'it acts in depends on the driver\'s wall-time delay'),
    mutant('goal_lock_never_waits', 'src/formation_bringup/src/formation_bringup/goal_lock.py',
           '            if self.answers.expected(answerers):',
           '            if False:',
           ['src/formation_bringup/test/unit/test_goal_lock.py', 'rostest:formation_bringup lockstep.test'],
           'robot_nodes does not wait for the formation node\'s answer: each round takes the goals that '
           'happened to come before it, and two runs of one seed part'),
    mutant('goal_lock_takes_the_latest_only', 'src/formation_bringup/src/formation_bringup/goal_lock.py',
           '        keys = sorted(k for k in self.by_stamp if k <= self.needed)',
           '        keys = sorted(self.by_stamp)[-1:]',
           ['src/formation_bringup/test/unit/test_goal_lock.py'],
           'a round takes the newest answer only, one from after the robot_poses it answers too'),
    mutant('cmd_batch_hides_cmd_vel', 'src/formation_common/src/formation_common/tick.py',
           "    others = [c for c in conns if getattr(c, 'endpoint_id', None) not in skip]",
           '    others = []',
           ['src/formation_bringup/test/unit/test_command_batch.py',
            'rostest:formation_bringup estop.test one_process:=true'],
           'with the commands batched for the simulator (one_process:=true), each robot\'s cmd_vel reaches '
           'nobody else: a bag, rostopic or a watchdog on the base command sees nothing'),
    mutant('cmd_batch_first_robot_only', 'src/formation_bringup/src/formation_bringup/command_batch.py',
           '        for name, cmd in items:\n',
           '        for name, cmd in items[:1]:\n',
           ['src/formation_bringup/test/unit/test_command_batch.py'],
           'robot_nodes\' /team_cmd_vel carries one robot of the tick: the simulator drives one turtle and '
           'the others coast to a stop'),
    mutant('sim_team_commands_ignored', 'src/headless_turtlesim/headless_turtlesim/src/headless_turtlesim/node.py',
           '    if team_cmd:\n        subscribe_team_commands(world, team_cmd)',
           '    if False:\n        subscribe_team_commands(world, team_cmd)',
           ['rostest:formation_bringup e2e.test formation:=square seed:=1 one_process:=true'],
           'the simulator does not read ~team_cmd_vel: with one_process:=true no turtle moves'),
    mutant('silence_ros_time_only', 'src/formation_common/src/formation_common/silence.py',
           '    return age > timeout and wall_age > timeout',
           '    return age > timeout',
           ['src/formation_common/test/unit/test_silence.py', T_DIST],
           'silence is a ROS-time timeout alone, for the agents, the coordinator and the emergency stop'),
    mutant('throttle_in_ros_time', 'src/formation_common/src/formation_common/throttle.py',
           '_SHARED = Throttle()\n',
           "_SHARED = Throttle(lambda: __import__('rospy').get_time())\n",
           ['rostest:formation_stabilization fast_clock.test'],
           'the throttled log lines count ROS time, as rospy\'s logwarn_throttle: under a 50x clock a '
           '5 s throttle lets a line through ten times a wall second'),
    mutant('throttle_one_period_for_all_keys', 'src/formation_common/src/formation_common/throttle.py',
           '            self.next[key] = now + float(period)\n',
           '            self.next = dict.fromkeys(list(self.next) + [key], now + float(period))\n',
           ['src/formation_common/test/unit/test_throttle.py'],
           'one period for every key, as rospy\'s throttle per line of code: one robot\'s warning hides '
           'another\'s'),
    mutant('sim_undriven_not_held', 'src/headless_turtlesim/headless_turtlesim/src/headless_turtlesim/step_loop.py',
           'slow = undriven if len(pacer.ever) < len(world.turtles) else asked',
           'slow = asked',
           ['rostest:headless_turtlesim undriven.test'],
           'the simulator runs free while a turtle has had no cmd_vel: a team being spawned is '
           'simulated at 80x and more for nothing, the start-up slower'),
    mutant('ctl_accepts_stale_goal', FRESH,
           '            if age > self.timeout:\n                states[kind] = (STALE, age)',
           '            if age > 10 * self.timeout:\n                states[kind] = (STALE, age)',
           [T_FRESH], 'first_turn_then_move drives on a pose or goal ten timeouts old'),
    mutant('config_workspace_unchecked', CONF,
           'if ws is not None and not (ws[0] <= x <= ws[2] and ws[1] <= y <= ws[3]):',
           'if ws is not None and not (ws[0] <= x <= ws[2] and ws[1] <= y <= ws[2]):',
           [T_CONF], 'a robot pose above the workspace checked against xmax instead of ymax'),
    # --- the safety filters -----------------------------------------------------------------
    mutant('bar_skips_adjacent_pairs', BAR,
           'i, j = np.triu_indices(n, 1)',
           'i, j = np.triu_indices(n, 2)',
           [T_SAFE], 'the central filter has no barrier for the pairs (k, k + 1)'),
    mutant('bar_skips_last_pair', BAR,
           "        for (i, j), hij, share in zip(np.asarray(pairs, int).reshape(-1, 2).tolist(),\n",
           "        for (i, j), hij, share in zip(np.asarray(pairs, int).reshape(-1, 2).tolist()[:-1],\n",
           [T_SAFE], 'the constraint rows leave out the last pair'),
    # (0.5 * share * gamma * hij in the pruning test was equivalent: it only keeps rows that the
    # caps cannot make active. Forgetting that both robots move prunes rows that can be.)
    mutant('bar_prune_one_robot_speed', BAR,
           'self.pair_reach = 2.0 * self.max_point_speed',
           'self.pair_reach = self.max_point_speed',
           [T_SAFE], 'the pruning of far pairs forgets that both robots move: an active row dropped'),
    mutant('bar_gamma_halved_in_row', BAR,
           '        b = share * self.gamma * hij\n',
           '        b = 0.5 * self.gamma * hij\n',
           [T_SAFE, T_DEC], 'the half share applied to every pair, the central filter\'s too'),
    mutant('bar_wall_normal_flipped', BAR,
           'entries += ((row, 2 * c, -nk[0]), (row, 2 * c + 1, -nk[1]))',
           'entries += ((row, 2 * c, nk[0]), (row, 2 * c + 1, nk[1]))',
           [T_SAFE], 'a wall\'s condition with the outward normal: it pushes into the wall'),
    mutant('bar_no_separation_speed', BAR,
           'b = max(b, -share * r * self.separation_speed)',
           'b = b',
           [T_SAFE], 'a pair already too close is asked for gamma h: more than the caps give, it freezes'),
    mutant('dec_share_ignored', DEC,
           'b = self.pair_rhs(dx, dy, h, 1.0 if age > self.pose_timeout else COOPERATING)',
           'b = self.pair_rhs(dx, dy, h)',
           [T_DEC], 'each robot takes the whole of every pair (shares dropped)'),
    mutant('dec_stale_share_half', DEC,
           'b = self.pair_rhs(dx, dy, h, 1.0 if age > self.pose_timeout else COOPERATING)',
           'b = self.pair_rhs(dx, dy, h, COOPERATING if age > self.pose_timeout else COOPERATING)',
           [T_DEC], 'a stale neighbour is trusted to take its half of the pair'),
    mutant('dec_stale_inflation_removed', DEC,
           "extra = self.max_linear * (others[:, 3] + max(0.0, float(pose_age)))",
           "extra = np.zeros(len(others))",
           [T_DEC], 'a neighbour counts at its last position, not inflated by its possible travel'),
    mutant('dec_fresh_ages_ignored', DEC,
           "extra = self.max_linear * (others[:, 3] + max(0.0, float(pose_age)))",
           "extra = np.where(others[:, 3] > self.pose_timeout, self.max_linear * others[:, 3], 0.0)",
           [T_DEC], 'the ages of fresh poses (a loaded machine, a motion-capture frame) are not accounted for'),
    mutant('qp2d_no_crossings', 'src/formation_safety/src/formation_safety/qp.py',
           "                    cross.append((d, x, y))",
           "                    pass",
           [T_DEC], "the per-robot QP looks only at single constraints' lines, not at their crossings (a corner)"),
    mutant('dec_stale_own_pose_drives', DEC,
           'if pose_age > self.pose_timeout:',
           'if pose_age > 10 * self.pose_timeout:',
           [T_DEC], 'a robot whose own pose is stale keeps driving'),
    mutant('dec_ignores_walls', DEC,
           '                    rows.append((-wnx, -wny, self.gamma * hk))\n',
           '                    pass\n',
           [T_DEC], 'the per-robot filter leaves out the walls\' rows: a robot drives through a wall\'s '
           'barrier'),
    mutant('dec_bias_mirrored', DEC,
           'right_push(ux, uy, -dx, -dy, self.point_distance',
           'right_push(ux, uy, dx, dy, self.point_distance',
           [T_DEC], 'the per-robot filter takes the neighbour for where it is not: the right-hand bias '
           'acts on a robot moving away from it, not on one approaching it'),
    mutant('cen_qp_on_a_feasible_nominal', CEN,
           '                if not (g @ x <= b + 1e-9).all():\n',
           '                if True:\n',
           [T_DEC], 'the central filter asks cvxopt for a nominal that already meets every row: its '
           'interior point can stop at its iteration limit (\'unknown\') at a worse point, taken'),
    mutant('cen_pose_ages_ignored', CEN,
           '        pairs, hp = self.pair_barriers(points, ages)\n',
           '        pairs, hp = self.pair_barriers(points)\n',
           [T_SAFE], 'the central filter takes late poses for current ones (a loaded machine: 0.378 m '
           'against 0.5 m in a bare root\'s make test)'),
    mutant('cen_node_arrival_as_pose_time', 'src/formation_safety/src/formation_safety/safety_filter.py',
           '            self.pose_t[i] = stamp if 0.0 < stamp <= now else now\n',
           '            self.pose_t[i] = now\n',
           ['rostest:formation_bringup late_pose.test'],
           'the central filter node dates a pose by its arrival: a pose that comes late looks fresh'),
    # (Dropping u_want[~active] = 0 was equivalent: the QP holds inactive robots at fixed_u = 0
    # and u_nom[~active] = 0 anyway; only the count of QPs changed.)
    mutant('cen_overrides_inactive', CEN,
           '        cmd[~active] = wanted[~active]\n',
           '',
           [T_SAFE], 'the central filter overwrites the command of a robot it does not control'),
    mutant('dl_hold_ends_at_a_let_through', 'src/formation_safety/src/formation_safety/deadlock.py',
           'if held or (still and key in self.held_since):',
           'if held:',
           [T_SAFE, 'src/formation_testbed/test/unit/test_closed_loop.py'],
           'the escape\'s hold ends at the first period let through at over 10 %: four turtles knotted on '
           'noisy Kobuki bases never back away (series 3 seed 17)'),
    # --- the controller ---------------------------------------------------------------------
    mutant('ctl_no_linear_cap', CTL,
           'v = clamp(self.linear_gain * dist * max(0.0, math.cos(err)), self.max_linear)',
           'v = self.linear_gain * dist * max(0.0, math.cos(err))',
           [T_CTL], 'the controller ignores its linear speed cap'),
    mutant('ctl_turns_wrong_way', CTL,
           'return angle_diff(math.atan2(dy, dx), yaw)',
           'return angle_diff(yaw, math.atan2(dy, dx))',
           [T_CTL], 'the heading error with the wrong sign: it turns away from the goal'),
    mutant('ctl_no_hysteresis', CTL,
           'elif self.mode == DRIVE and abs(err) > self.reorient_angle:',
           'elif self.mode == DRIVE and abs(err) > self.angle_tolerance:',
           [T_CTL], 'DRIVE -> TURN at angle_tolerance: it chatters between the modes'),
    # --- poses --------------------------------------------------------------------------------
    mutant('conv_quaternion_sign', CONV,
           'qz, qw = math.sin(half), math.cos(half)',
           'qz, qw = -math.sin(half), math.cos(half)',
           [T_CONV], 'pose_conv publishes the yaw negated'),
    mutant('geom_yaw_sign', GEOM,
           'return math.atan2(2.0 * (qw * qz + qx * qy), qw * qw + qx * qx - qy * qy - qz * qz)',
           'return math.atan2(-2.0 * (qw * qz + qx * qy), qw * qw + qx * qx - qy * qy - qz * qz)',
           [T_GEOM, T_FRESH], 'quaternion -> yaw with the wrong sign'),
    mutant('geom_yaw_unnormalised', GEOM,
           'qw * qw + qx * qx - qy * qy - qz * qz)',
           '1.0 - 2.0 * (qy * qy + qz * qz))',
           [T_GEOM, T_FRESH], 'the textbook yaw, wrong for a quaternion that is not unit'),
    # --- parameters -------------------------------------------------------------------------
    mutant('params_accepts_infinity', PARAMS,
           '    if not math.isfinite(v):\n',
           '    if math.isnan(v):\n',
           [T_PARAMS], 'a parameter check that lets +-inf through'),
    mutant('params_bool_is_number', PARAMS,
           'return isinstance(value, numbers.Real) and not isinstance(value, bool)',
           'return isinstance(value, numbers.Real)',
           [T_PARAMS], 'true accepted as the number 1'),
    # --- the testbed and the simulator --------------------------------------------------------
    mutant('lossy_drops_nothing', LOSSY,
           'self.drop, self.max_delay = drop, max_delay',
           'self.drop, self.max_delay = 0.0, max_delay',
           [T_TESTBED], 'the lossy link drops nothing'),
    mutant('lossy_reorders', LOSSY,
           'release = max(now + self.rng.uniform(0.0, self.max_delay), self.last_release)',
           'release = now + self.rng.uniform(0.0, self.max_delay)',
           [T_TESTBED], 'the lossy link delivers out of order (TCPROS keeps the order)'),
    mutant('kin_wrap_0_2pi', KIN,
           'return theta - 2 * PI * np.floor((theta + PI) / (2 * PI))',
           'return theta - 2 * PI * np.floor(theta / (2 * PI))',
           [T_KIN], 'angles wrapped into [0, 2 PI) instead of turtlesim\'s [-PI, PI)'),
    mutant('kin_no_y_clamp', KIN,
           '            np.clip(self.yq, 0.0, world, out=self.yq)\n',
           '',
           [T_KIN], 'a turtle leaves the world through the top or bottom wall'),
    mutant('kin_timeout_never', KIN,
           'stale = (now - self.last_cmd) > timeout',
           'stale = (now - self.last_cmd) > 10 * timeout',
           [T_KIN], 'a command keeps acting ten times longer than turtlesim\'s 1 s'),
    mutant('sim_pacer_counts_twice', 'src/headless_turtlesim/headless_turtlesim/src/headless_turtlesim/world.py',
           '                    t.base.command(cmd[0], cmd[1], cmd[2], self.step_count)\n',
           '                    t.base.command(cmd[0], cmd[1], cmd[2], self.step_count)\n'
           '                if self.pacer is not None and cmd is not None:\n'
           '                    self.pacer.commanded(t, self.step_count - 1)\n',
           ['src/headless_turtlesim/headless_turtlesim/test/unit/test_bases.py'],
           'the paced simulator counts a command again, a step early, where it applies it (the old '
           'rule: a 0.25 s stall when two ticks are four steps apart)'),
    mutant('conf_formation_fit_unchecked', CONF,
           '    if np.any((w <= room_w + 1e-9) & (h <= room_h + 1e-9)):\n',
           '    if True:\n',
           [T_CONF], 'a formation larger than the arena is accepted: goals clamped to the walls for ever'),
    mutant('dl_escape_time_fixed', 'src/formation_safety/src/formation_safety/defaults.py',
           "    return ESCAPE_DISTANCE / (0.5 * float(values['max_linear']))",
           "    return float(values['escape_time'])",
           [T_SAFE, 'src/formation_testbed/test/unit/test_closed_loop.py'],
           'an unset ~escape_time is 1 s at any cap: a Burger backs off 0.1 m, and four knotted turtles '
           'meet again (series 3 seed 134 on turtlebot3 bases)'),
    mutant('conf_goals_clamped_to_the_wall', CONF,
           'def clamp_goals(goals, ws, margin=WALL_MARGIN):',
           'def clamp_goals(goals, ws, margin=0.0):',
           [T_CONF, T_DIST, 'src/formation_testbed/test/unit/test_closed_loop.py'],
           'goals clamped to the wall itself, not the wall margin inside it: a slot the filter keeps a robot '
           'from reaches no further in, and the robot is held against the wall for ever (series 3 seed 92 '
           'on Kobuki bases)'),
    mutant('launch_spacing_not_passed', 'src/formation_bringup/launch/formation.launch',
           '    <rosparam command="load" file="$(arg config)"/>\n'
           '    <param if="$(eval arg(\'config\') == arg(\'default_config\'))" name="formation" value="$(arg formation)"/>\n'
           '    <!-- with a filter: formations with slots closer than safety_distance are refused, under twice it warned of -->\n'
           '    <param if="$(arg any_safety)" name="safety_distance" value="$(arg safety_distance)"/>\n'
           '  </node>\n'
           '  <!-- distributed:=true',
           '    <rosparam command="load" file="$(arg config)"/>\n'
           '    <param if="$(eval arg(\'config\') == arg(\'default_config\'))" name="formation" value="$(arg formation)"/>\n'
           '  </node>\n'
           '  <!-- distributed:=true',
           ['rostest:formation_bringup launch_errors.test'],
           'the launch files do not give the formation node the filter\'s safety distance: a formation '
           'the filter can never let the robots hold starts, and runs for ever'),
    mutant('launch_robot_processes_one_name', 'src/formation_bringup/launch/robot_nodes.launch',
           '<node pkg="formation_bringup" type="robot_nodes" name="$(arg name)"',
           '<node pkg="formation_bringup" type="robot_nodes" name="robot_nodes"',
           ['rostest:formation_bringup robot_names.test one_process:=true safety:=true robot_processes:=2'],
           'robot_processes:=2 starts both robot_nodes processes under one name: the second replaces '
           'the first, and half of the robots have no controller'),
    mutant('team_feed_repeats_old_poses', 'src/formation_bringup/src/formation_bringup/robot_nodes.py',
           'if last is not None and stamp <= last and last - stamp < 1.0:',
           'if False:',
           ['src/formation_bringup/test/unit/test_team_pose_feed.py'],
           'robot_nodes fed from /team_poses republishes a robot\'s old pose, stamped now, when its '
           'localization gave nothing new: a stale robot pose looks fresh to the controller and filter'),
    mutant('proc_supervise_no_subreaper', 'src/formation_common/src/formation_common/processes.py',
           '    become_subreaper()\n    # The handlers first',
           '    # The handlers first',
           ['src/formation_common/test/unit/test_processes.py'],
           'launch_agents and launch_machines do not take in the nodes their roslaunch leaves running when it '
           'ends during start-up: orphans of init, they run on without a launch'),
    mutant('proc_supervise_same_group', 'src/formation_common/src/formation_common/processes.py',
           'subprocess.Popen(list(args), process_group=0, pass_fds=pass_fds) if',
           'subprocess.Popen(list(args), pass_fds=pass_fds) if',
           ['src/formation_common/test/unit/test_processes.py'],
           'the supervised roslaunch stays in its parent\'s process group: the signal roslaunch sends that '
           'group reaches it twice (directly, and once more passed on)'),
    mutant('conf_slots_spacing_unchecked', CONF,
           '    if d < safety_distance - 1e-9:\n',
           '    if False:\n',
           [T_CONF], 'a formation whose slots are closer than the safety distance is accepted: the filter '
           'holds the robots against each other for ever'),
    # --- the pause (~set_paused) -------------------------------------------------------------------
    mutant('pause_node_ignored', 'src/formation_stabilization/src/formation_stabilization/node.py',
           '                if self.hold.paused:\n',
           '                if False:\n',
           ['rostest:formation_bringup pause.test'],
           'the formation node answers set_paused but its goals go on: the turtles keep driving'),
    mutant('pause_agent_moves_hold', 'src/formation_stabilization/src/formation_stabilization/pause.py',
           '        if self.at is None:\n            self.at = {',
           '        if True:\n            self.at = {',
           ['src/formation_stabilization/test/unit/test_distributed.py'],
           'a second pause request takes new holds: a robot creeps on by each request'),
    # --- a lab's topics (localization:=, base_cmd_vel:=) --------------------------------------------
    mutant('lab_filter_not_on_base_topic', 'src/formation_bringup/launch/agent.launch',
           '      <remap from="team_poses" to="/team_poses"/>\n      <remap from="cmd_vel" to="$(arg base_cmd_vel)"/>\n',
           '      <remap from="team_poses" to="/team_poses"/>\n',
           ['src/formation_bringup/test/unit/test_lab_topics.py'],
           'base_cmd_vel:= is not the robot filter\'s output: a TurtleBot 2 never hears a command'),
    # --- the emergency stop ------------------------------------------------------------------------
    mutant('estop_filter_ignores_stop', 'src/formation_safety/src/formation_safety/robot_filter_node.py',
           "        if estop.halted(self.estop):   # the lab's emergency stop (zero until released), or shutdown\n",
           "        if False:\n",
           ['rostest:formation_bringup estop.test safety:=robot'],
           'a robot\'s own filter (its last layer before the base) ignores the emergency stop: a controller '
           'that still asks for motion drives it'),
    mutant('estop_no_trip_on_silence', 'src/formation_safety/src/formation_safety/estop.py',
           "        if not silent or not self.armed:\n",
           "        if True:\n",
           ['src/formation_safety/test/unit/test_estop.py'],
           'the emergency stop never trips by itself: a robot nobody sees any more drives on'),
    # --- across machines (make test-hosts runs them for real; these are the launch and the check) ---
    mutant('hosts_machine_not_default', 'src/formation_bringup/src/formation_bringup/hosts.py',
           "        attrs.append(('default', 'true'))\n",
           "        attrs.append(('default', 'false'))\n",
           ['src/formation_bringup/test/unit/test_machines_launch.py'],
           'the robots\' <machine> is not the default in its group: every robot\'s nodes run on the lab computer'),
    mutant('address_check_any_address', 'src/formation_bringup/src/formation_bringup/address_check.py',
           '            s.bind((address, 0))\n',
           '            pass\n',
           ['src/formation_bringup/test/unit/test_address_check.py'],
           'the env-loader does not check that ROS_IP is this host\'s: a robot with a wrong one starts, '
           'and no data flows'),
    # --- the bag replay -------------------------------------------------------------------------
    mutant('replay_skips_service_call', REPLAY,
           'for j in range(cur + 1, k + 1):',
           'for j in range(cur + 2, k + 1):',
           ['rostest:rosbag_tests replay.test series:=1'],
           'the golden replay skips the bag\'s set_formation call'),
]


# --- running them ---------------------------------------------------------------------------

class Restore:
    """Writes a file's original text back: on exit of a ``with``, at interpreter exit, and from
    the SIGINT / SIGTERM handler (which raise, so the ``finally`` blocks run)."""

    def __init__(self, path, text):
        self.path, self.text, self.done = path, text, False
        atexit.register(self.restore)

    def restore(self):
        if not self.done:
            with open(self.path, 'w') as f:
                f.write(self.text)
            self.done = True

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.restore()
        atexit.unregister(self.restore)
        return False


def apply(path, old, new):
    """Mutates the file at ``path``: returns a Restore of its original text (a context
    manager); ValueError (and the file untouched) when ``old`` is not there exactly once."""
    with open(path) as f:
        text = f.read()
    count = text.count(old)
    if count != 1:
        raise ValueError('the text to replace occurs %d times in %s' % (count, path))
    restore = Restore(path, text)
    with open(path, 'w') as f:
        f.write(text.replace(old, new))
    return restore


def occurrences(m, root=ROOT):
    with open(os.path.join(root, m['file'])) as f:
        return f.read().count(m['old'])


def commands(tests):
    """The commands that run ``tests``: one pytest for the pytest ids, one rostest each."""
    ids = [t for t in tests if not t.startswith('rostest:')]
    out = [PYTEST + ids] if ids else []
    for t in tests:
        if t.startswith('rostest:'):
            # not --text: rostest's exit status then says whether the test node's tests failed
            out.append(['rostest', '--results-base-dir', RESULTS] + t[len('rostest:'):].split())
    return out


def run(cmd, timeout, log):
    """Runs cmd in its own process group from the workspace; returns 'pass', 'fail' or
    'timeout'. The whole group is killed on a timeout or an interrupt."""
    env = dict(os.environ, PYTHONDONTWRITEBYTECODE='1')
    with open(log, 'ab') as out:
        out.write(('\n$ %s\n' % ' '.join(cmd)).encode())
        out.flush()
        proc = subprocess.Popen(cmd, cwd=ROOT, env=env, stdout=out, stderr=subprocess.STDOUT,
                                start_new_session=True)
        try:
            rc = proc.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            _kill(proc)
            return 'timeout'
        except BaseException:
            _kill(proc)
            raise
    return 'pass' if rc == 0 else 'fail'


def _kill(proc):
    try:
        os.killpg(proc.pid, signal.SIGKILL)
    except ProcessLookupError:
        pass
    proc.wait()


def run_tests(tests, log):
    """'pass' when every command passes, else the first 'fail' or 'timeout' (and the rest are
    not run)."""
    for cmd in commands(tests):
        timeout = ROSTEST_TIMEOUT if cmd[0] == 'rostest' else TIMEOUT
        started = time.time()
        outcome = run(cmd, timeout, log)
        if outcome == 'pass' and cmd[0] == 'rostest':
            # rostest exits 0 when the launch died before its test node reported (an empty
            # result file, "TESTS: 0"): that is a failure, as `make rostest` counts it
            empty = check_test_results.problems([RESULTS], since=started - 1.0)
            if empty:
                with open(log, 'a') as out:
                    out.writelines('check_test_results: %s: %s\n' % p for p in empty)
                outcome = 'fail'
        if outcome != 'pass':
            return outcome
    return 'pass'


def run_mutant(m, log):
    """(status, seconds) of one mutant: KILLED, SURVIVED or BROKEN. The file is restored
    before this returns, whatever happened."""
    start = time.monotonic()
    try:
        restore = apply(os.path.join(ROOT, m['file']), m['old'], m['new'])
    except ValueError:
        return 'BROKEN', 0.0, []
    offset = os.path.getsize(log) if os.path.exists(log) else 0
    with restore:
        outcome = run_tests(m['tests'], log)
    status = 'SURVIVED' if outcome == 'pass' else 'KILLED' if outcome == 'fail' else 'KILLED (timeout)'
    return status, time.monotonic() - start, failed_tests(log, offset)


FAILED = re.compile(r'^(?:FAILED|ERROR) (\S+)|^\[([\w.-]+/\w+)\]\[(?:FAILURE|ERROR)\]', re.M)


def failed_tests(log, offset):
    """The tests the log says failed after ``offset``: pytest's node ids (FAILED path::test) and
    rostest's [pkg.rosunit-name/test][FAILURE]."""
    with open(log, errors='replace') as f:
        f.seek(offset)
        text = f.read()
    out = []
    for a, b in FAILED.findall(text):
        name = a or b
        if name not in out:
            out.append(name)
    return out


def dirty(files):
    """The files of ``files`` with uncommitted changes (git status)."""
    out = subprocess.run(['git', 'status', '--porcelain', '--'] + sorted(set(files)), cwd=ROOT,
                         capture_output=True, text=True, check=True).stdout
    return [line[3:] for line in out.splitlines() if line.strip()]


def _short(test):
    """A test as the table shows it: the file's name and the test (rostest's as it names it)."""
    if '.rosunit-' in test:                     # rostest's pkg.rosunit-NAME/test
        return test.split('.rosunit-', 1)[1]
    return test.split('/')[-1]


def table(rows):
    """The result table in Markdown (doc/testing.md takes it as it is): each mutant, its file,
    what it runs, the result and the first test that failed."""
    lines = ['| mutant | file | runs | result | first failing test | s |', '|---|---|---|---|---|---|']
    for m, status, secs, killers in rows:
        runs = ', '.join('`%s`' % (t[len('rostest:'):] if t.startswith('rostest:') else t.split('/')[-1])
                         for t in m['tests'])
        first = '`%s`' % _short(killers[0]) if killers else ''
        lines.append('| `%s` | %s | %s | %s | %s | %.0f |' % (m['name'], m['file'].split('/')[-1], runs, status,
                                                           first, secs))
    return '\n'.join(lines)


def _interrupted(signum, frame):
    raise KeyboardInterrupt('signal %d' % signum)


def install_handlers():
    """SIGTERM (and SIGINT) raise KeyboardInterrupt: the ``finally`` of the running mutant
    writes its file back and the tests' process group is killed."""
    signal.signal(signal.SIGTERM, _interrupted)
    signal.signal(signal.SIGINT, _interrupted)


def baseline(mutants, log):
    """Every test of ``mutants`` once, on the unmutated tree: 'pass', 'fail' or 'timeout'."""
    tests = []
    for m in mutants:
        tests.extend(t for t in m['tests'] if t not in tests)
    print('baseline: %d test files / rostests on the unmutated tree ...' % len(tests), flush=True)
    return run_tests(tests, log)


def run_mutants(mutants, log):
    """[(mutant, status, seconds, failed tests)], each mutant in turn, a line printed for each."""
    rows = []
    for k, m in enumerate(mutants, 1):
        print('[%2d/%d] %-28s ' % (k, len(mutants), m['name']), end='', flush=True)
        status, secs, killers = run_mutant(m, log)
        rows.append((m, status, secs, killers))
        print('%s (%.0f s)%s' % (status, secs, ': ' + ', '.join(killers) if killers else ''), flush=True)
    return rows


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    ap.add_argument('--list', action='store_true', help='print the mutants and exit')
    ap.add_argument('--only', nargs='+', metavar='NAME', help='run only these mutants')
    ap.add_argument('--json', metavar='OUT', help='write the results as JSON')
    ap.add_argument('--log', default=os.path.join(ROOT, 'build', 'mutate.log'),
                    help='where the tests\' output goes (default build/mutate.log)')
    ap.add_argument('--no-baseline', action='store_true', help='skip the run of the tests on the unmutated tree')
    ap.add_argument('--no-rostest', action='store_true', help='skip the mutants caught by a rostest')
    ap.add_argument('--allow-dirty', action='store_true', help='run although a target file has uncommitted changes')
    args = ap.parse_args(argv)

    mutants = MUTANTS
    if args.only:
        unknown = sorted(set(args.only) - {m['name'] for m in MUTANTS})
        if unknown:
            ap.error('no such mutant: %s' % ', '.join(unknown))
        mutants = [m for m in MUTANTS if m['name'] in args.only]
    if args.no_rostest:
        mutants = [m for m in mutants if not any(t.startswith('rostest:') for t in m['tests'])]
    if args.list:
        for m in mutants:
            print('%-28s %s: %s\n%28s tests: %s' % (m['name'], m['file'], m['why'], '', ' '.join(m['tests'])))
        return 0

    changed = dirty([m['file'] for m in mutants])
    if changed:
        print('mutate: uncommitted changes in %s: commit or stash them first (a crash must be '
              'undone by git checkout), or --allow-dirty' % ', '.join(changed), file=sys.stderr)
        if not args.allow_dirty:
            return 2
    os.makedirs(os.path.dirname(os.path.abspath(args.log)), exist_ok=True)
    open(args.log, 'w').close()
    install_handlers()
    began = time.monotonic()
    if not args.no_baseline:
        outcome = baseline(mutants, args.log)
        if outcome != 'pass':
            print('mutate: the tests do not pass on the unmutated tree (%s; see %s)' % (outcome, args.log),
                  file=sys.stderr)
            return 2
    try:
        rows = run_mutants(mutants, args.log)
    except KeyboardInterrupt:
        print('\nmutate: interrupted; the mutated file was written back', file=sys.stderr)
        return 130
    total = time.monotonic() - began
    survived = [m['name'] for m, s, _, _ in rows if s == 'SURVIVED']
    broken = [m['name'] for m, s, _, _ in rows if s == 'BROKEN']
    print()
    print(table(rows))
    print('\n%d mutants: %d killed, %d survived, %d broken; %.0f s (%s)'
          % (len(rows), len(rows) - len(survived) - len(broken), len(survived), len(broken), total,
             datetime.date.today().isoformat()))
    if survived:
        print('survived: %s' % ', '.join(survived))
    if broken:
        print('broken (the list is out of date): %s' % ', '.join(broken))
    if args.json:
        with open(args.json, 'w') as f:
            json.dump(dict(date=datetime.datetime.now().isoformat(timespec='seconds'), seconds=round(total, 1),
                           results=[dict(name=m['name'], file=m['file'], tests=m['tests'], status=s,
                                         seconds=round(secs, 1), failed=k) for m, s, secs, k in rows]),
                      f, indent=1)
    return 1 if survived or broken else 0


if __name__ == '__main__':
    sys.exit(main())
