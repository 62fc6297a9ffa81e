"""The rospy node `turtlesim`: its parameters read and checked, its world, services and step loop started.

Private parameters:
  ~background_r, ~background_g, ~background_b (int, 69, 86, 255): canvas colour, set when
      absent, read at start-up and on clear and reset.
  ~real_time_factor (float, 1.0): with /use_sim_time true, how many times faster than wall
      time the simulator steps and publishes /clock; 0 = as fast as it can.
  ~spawn (list of {name, x, y, theta}, none): turtles to start with instead of turtle1.
  ~random_spawn ({count, seed}, none): count turtles turtle0.. at seeded random positions
      at least 1 m from the walls, instead of (or after those of ~spawn) turtle1.
  ~snapshot_path (str, $ROS_HOME/turtlesim.png): where ~snapshot writes the PNG.
  ~snapshot_on_exit (bool, false): write the snapshot at shutdown too.
  ~pace (float s, 0 = off): with /use_sim_time true, never step more than this (rounded up
      to whole 16 ms steps) past the latest cmd_vel of any turtle that is being driven; set
      it to the drivers' control period (formation.launch: 0.05, the controllers' 20 Hz).
  ~pace_timeout (float, wall s, 1.0): stop waiting for a turtle whose commands have not come
      for this long (a paused or dead driver) until its next command.
  ~undriven_real_time_factor (float, 0 = off): with pacing on, while a turtle has had no
      cmd_vel yet, step no faster than this times real time (nor faster than ~real_time_factor
      asks). A team still being spawned is not paced by its drivers, and a simulator running
      free there, at 80x and more, only takes the CPU the start-up needs: formation.launch sets
      1 (four turtles: start-up 6.4-7.0 s free, 5.3-5.4 s held; doc/pacing.md, section 7).
  ~publish_period (float s of simulated time, 0 = every step, turtlesim's): with /use_sim_time
      true, publish /clock and every turtle's pose and color_sensor only at the first step at
      or after each multiple of this (the steps stay 16 ms; a pose is the turtle's latest). Set
      it to the drivers' control period, of which every driver's period is a multiple
      (formation.launch: 0.05): their ticks fall on the same steps as with /clock every step,
      for a third of the messages (doc/pacing.md).
  ~team_poses_rate (float Hz of the simulator's time, 0 = off): publish every turtle's pose in
      one team_poses message at this rate (formation.launch: 20, for the per-robot safety filters).
  ~base (str, ideal): the base and localization models (headless_turtlesim.bases.PROFILES):
      ideal (turtlesim exactly), turtlebot2 or turtlebot3; each figure can be set on its own:
  ~base_latency (s): command latency, in whole 16 ms steps (the nearest);
  ~base_max_linear (m/s), ~base_max_angular (rad/s): the base's caps (inf: none);
  ~base_linear_accel (m/s^2), ~base_angular_accel (rad/s^2): acceleration limits (inf: none);
  ~base_cmd_timeout (s): the base stops this long after its last command (ideal: turtlesim's 1);
  ~pose_rate (Hz of simulated time; inf or above 62.5: every step), ~pose_latency (s, whole
      steps), ~pose_noise_xy (m), ~pose_noise_theta (rad): the pose topic's stream, Gaussian noise;
  ~noise_seed (int, 0): with the turtle's name, seeds its pose noise.
  ~team_cmd_vel (str, '' = none): also take commands from this formation_msgs/TeamCommands
      topic: each entry is applied to the turtle it names exactly as a message on that turtle's
      cmd_vel (formation.launch, one_process:=true: /team_cmd_vel, robot_nodes' one message a
      tick instead of one cmd_vel delivery per robot; names of no turtle are ignored).
  ~pipelined (bool, false): with ~team_cmd_vel, simulated time and ~pace: the commands of a
      TeamCommands stamped with the tick it answers (robot_nodes stamps the /team_poses of its
      round) act ceil(~pace / 16 ms) steps after that tick, whenever they come, and the
      simulator steps on while the drivers compute them (pacing.Pipeline): the same steps at
      any speed, and the two sides overlap (formation.launch sets it with one_process:=true).
  ~rospy_internals (bool, true): use the rospy 1.15 internals of
      headless_turtlesim.rospy_internals for speed; false (or another rospy) uses public API.

Topics:
  /clock (rosgraph_msgs/Clock, published, with /use_sim_time true only): one per 16 ms step
      (or per ~publish_period).
  <turtle>/cmd_vel (geometry_msgs/Twist, subscribed, queue 1): linear.x, linear.y, angular.z.
  <turtle>/pose (turtlesim/Pose, published every step, or with /clock per ~publish_period).
  <turtle>/color_sensor (turtlesim/Color, published with the pose while it has subscribers).
  team_poses (formation_msgs/TeamPoses, published at ~team_poses_rate when it is > 0): every
      turtle's x, y, theta in frame world, stamped with the step's time.
  ~team_cmd_vel's topic (formation_msgs/TeamCommands, subscribed when set): commands for
      several turtles in one message, each as on its cmd_vel.

Services:
  spawn (turtlesim/Spawn), kill (turtlesim/Kill), clear (std_srvs/Empty),
  reset (std_srvs/Empty), ~snapshot (std_srvs/Trigger): services.Services.
  <turtle>/set_pen (turtlesim/SetPen), <turtle>/teleport_absolute (turtlesim/TeleportAbsolute),
  <turtle>/teleport_relative (turtlesim/TeleportRelative): turtle.Turtle.
"""
import math
import os
import random
import threading

import rospkg
import rospy

from headless_turtlesim import bases, png
from headless_turtlesim.handoff import Handoff
from headless_turtlesim.kinematics import DT, WORLD, valid
from headless_turtlesim.names import name_error
from headless_turtlesim.pacing import Pacer, Pipeline
from headless_turtlesim.raster import DEFAULT_BACKGROUND
from headless_turtlesim.rospy_internals import Internals
from headless_turtlesim.services import Services
from headless_turtlesim.step_loop import StepLoop
from headless_turtlesim.team_poses import TeamPosesPublisher
from headless_turtlesim.world import World

SPAWN_MARGIN = 1.0    # metres kept free along the walls by ~random_spawn


def subscribe_team_commands(world, topic):
    """Take every command of each formation_msgs/TeamCommands on ``topic`` (~team_cmd_vel) as a
    message on the named turtle's cmd_vel, all at the step the message came (no queue limit:
    two ticks' messages from one publisher in one read are both taken); with the world's
    ``pipeline`` (~pipelined) and a stamped message, all at a fixed number of steps after the
    tick of its stamp (pacing.Pipeline)."""
    from formation_msgs.msg import TeamCommands

    def on_batch(msg):
        if len(msg.names) != len(msg.commands):
            rospy.logwarn_throttle(1.0, 'Ignoring a %s with %d names and %d commands'
                                   % (topic, len(msg.names), len(msg.commands)))
            return
        step = world.step_count
        tick = None if world.pipeline is None else world.pipeline.tick_step(msg.header.stamp.to_nsec())
        turtles = {t.name: t for t in list(world.turtles)}
        for name, cmd in zip(msg.names, msg.commands):
            t = turtles.get(name)
            if t is not None and t.alive:
                t.command(world, cmd, step, tick)
    return rospy.Subscriber(topic, TeamCommands, on_batch, queue_size=None)


class ConfigError(Exception):
    """A private parameter the node cannot work with."""


def read_initial():
    """The (name, x, y, theta) turtles asked for by ~spawn and ~random_spawn, or [] for turtle1."""
    out = []
    spawn = rospy.get_param('~spawn', [])
    if not isinstance(spawn, list):
        raise ConfigError('~spawn must be a list of {name, x, y, theta}, got %r' % (spawn,))
    for k, s in enumerate(spawn):
        if not isinstance(s, dict) or 'x' not in s or 'y' not in s:
            raise ConfigError('~spawn[%d] must be a map with x and y (name, theta optional): %r' % (k, s))
        name, x, y, theta = str(s.get('name', '')), s['x'], s['y'], s.get('theta', 0.0)
        if not valid(x, y, theta) or isinstance(x, bool):
            raise ConfigError('~spawn[%d] has a non-numeric, non-finite or absurd pose: %r' % (k, s))
        if name and name_error(name):
            raise ConfigError('~spawn[%d]: %s' % (k, name_error(name)))
        out.append((name, float(x), float(y), float(theta)))
    rs = rospy.get_param('~random_spawn', None)
    if rs is not None:
        if not isinstance(rs, dict):
            raise ConfigError('~random_spawn must be a map {count, seed}, got %r' % (rs,))
        count, seed = rs.get('count', 0), rs.get('seed', 0)
        if not isinstance(count, int) or isinstance(count, bool) or count < 0:
            raise ConfigError('~random_spawn/count must be a non-negative integer, got %r' % (count,))
        rng = random.Random(seed)
        for k in range(count):
            x = rng.uniform(SPAWN_MARGIN, WORLD - SPAWN_MARGIN)
            y = rng.uniform(SPAWN_MARGIN, WORLD - SPAWN_MARGIN)
            theta = rng.uniform(-math.pi, math.pi)
            out.append(('turtle%d' % k, x, y, theta))
    names = [n for n, _, _, _ in out if n]
    if len(names) != len(set(names)):
        raise ConfigError('~spawn and ~random_spawn give the same name twice: %s' % names)
    return out


def read_base():
    """(profile name, its figures with the ~base_* and ~pose_* overrides, noise seed)."""
    name = rospy.get_param('~base', 'ideal')
    overrides = {}
    for key, param in bases.PARAMS.items():
        if rospy.has_param('~' + param):
            overrides[key] = rospy.get_param('~' + param)
    try:
        fig = bases.resolve(name, overrides)
    except bases.BaseConfigError as e:
        raise ConfigError(str(e))
    seed = rospy.get_param('~noise_seed', 0)
    if isinstance(seed, bool) or not isinstance(seed, int):
        raise ConfigError('~noise_seed must be an integer, got %r' % (seed,))
    return name, fig, seed


def main():
    """Run the headless turtlesim node (name `turtlesim`); its parameters are in the module docstring."""
    rospy.init_node('turtlesim')
    for c, v in zip('rgb', DEFAULT_BACKGROUND):
        if not rospy.has_param('~background_' + c):
            rospy.set_param('~background_' + c, v)
    try:
        sim_time = bool(rospy.get_param('/use_sim_time', False))
        factor = rospy.get_param('~real_time_factor', 1.0)
        if isinstance(factor, bool) or not valid(factor) or float(factor) < 0:
            raise ConfigError('~real_time_factor must be a finite number >= 0, got %r' % (factor,))
        initial = read_initial()
        pace = rospy.get_param('~pace', 0.0)
        if isinstance(pace, bool) or not valid(pace) or float(pace) < 0:
            raise ConfigError('~pace must be a finite number of seconds >= 0 (0: off), got %r' % (pace,))
        pace_timeout = rospy.get_param('~pace_timeout', 1.0)
        if isinstance(pace_timeout, bool) or not valid(pace_timeout) or float(pace_timeout) <= 0:
            raise ConfigError('~pace_timeout must be a finite number of seconds > 0, got %r' % (pace_timeout,))
        undriven = rospy.get_param('~undriven_real_time_factor', 0.0)
        if isinstance(undriven, bool) or not valid(undriven) or float(undriven) < 0:
            raise ConfigError('~undriven_real_time_factor must be a finite number >= 0 (0: off), got %r'
                              % (undriven,))
        publish_period = rospy.get_param('~publish_period', 0.0)
        if isinstance(publish_period, bool) or not valid(publish_period) or float(publish_period) < 0:
            raise ConfigError('~publish_period must be a finite number of seconds >= 0 (0: every step), '
                              'got %r' % (publish_period,))
        if 0 < float(pace) < float(publish_period):
            raise ConfigError('~publish_period (%g s) must not be longer than ~pace (%g s): a driver '
                              'ticking every ~pace would wait for a /clock the pacing never lets come'
                              % (float(publish_period), float(pace)))
        team_rate = rospy.get_param('~team_poses_rate', 0.0)
        if isinstance(team_rate, bool) or not valid(team_rate) or float(team_rate) < 0:
            raise ConfigError('~team_poses_rate must be a finite number of Hz >= 0 (0: off), got %r' % (team_rate,))
        base_name, base_fig, noise_seed = read_base()
        team_cmd = rospy.get_param('~team_cmd_vel', '')
        if not isinstance(team_cmd, str) or team_cmd.startswith('~') or any(c.isspace() for c in team_cmd):
            raise ConfigError('~team_cmd_vel must be a topic name (or empty: none), got %r' % (team_cmd,))
        pipelined = rospy.get_param('~pipelined', False)
        if not isinstance(pipelined, bool):
            raise ConfigError('~pipelined must be true or false, got %r' % (pipelined,))
        if pipelined and not (team_cmd and sim_time and float(pace) > 0):
            raise ConfigError('~pipelined needs ~team_cmd_vel, simulated time (/use_sim_time) and ~pace > 0: '
                              'the commands of a tick act a fixed number of steps after it, in lockstep')
        use_internals = rospy.get_param('~rospy_internals', True)
        if not isinstance(use_internals, bool):
            raise ConfigError('~rospy_internals must be true or false, got %r' % (use_internals,))
    except ConfigError as e:
        rospy.logfatal(str(e))
        raise SystemExit(1)
    path = os.path.expanduser(str(rospy.get_param(
        '~snapshot_path', os.path.join(rospkg.get_ros_home(), 'turtlesim.png'))))
    on_exit = bool(rospy.get_param('~snapshot_on_exit', False))

    internals = Internals(use_internals)
    if sim_time:
        # rospy subscribed this node to /clock; it is the one publishing it, so the simulator
        # sets rospy's time directly each step: one connection and deserialisation less per step.
        internals.own_clock()
    # Pacing (sim time only): no step more than `pace` past any driven turtle's last command.
    pacer = Pacer(float(pace), DT, float(pace_timeout)) if sim_time and float(pace) > 0 else None
    stop = threading.Event()         # the step loop's stop flag, set from rospy's shutdown hook
    team = TeamPosesPublisher(float(team_rate), publisher=internals.unqueued_publisher if sim_time else None) \
        if float(team_rate) > 0 else None
    world = World(sim_time, float(factor), initial, Handoff(stop, pacer), pacer, internals, team,
                  base_fig, noise_seed)
    if pipelined:
        world.pipeline = Pipeline(float(pace), DT)
    loop = StepLoop(world, float(factor), stop, float(publish_period) if sim_time else 0.0,
                    undriven_factor=float(undriven) if pacer else 0.0)
    rospy.loginfo('Starting turtlesim with node name %s (%s)' % (rospy.get_name(), internals.describe()))
    if sim_time:
        rospy.loginfo('Simulated time: publishing /clock, %s%s' % (
            'as fast as possible' if factor == 0 else '%gx real time' % factor,
            ', paced to within %d steps of every driven turtle\'s last cmd_vel' % pacer.lead
            if pacer else '') + (', /clock and poses every %g s' % float(publish_period)
                                 if float(publish_period) > 0 else '')
            + (', at most %gx real time while a turtle has had no cmd_vel' % loop.undriven_factor
               if loop.undriven_factor else ''))
    else:
        for name in ('~real_time_factor', '~pace', '~publish_period', '~undriven_real_time_factor'):
            if rospy.has_param(name):
                rospy.logwarn('%s is ignored: /use_sim_time is not true, so turtlesim runs on wall '
                              'time at 1x' % name)
    if world.models:
        rospy.loginfo(bases.describe(base_name, base_fig))
    Services(world, path).advertise()
    if team_cmd:
        subscribe_team_commands(world, team_cmd)
        rospy.loginfo('Taking commands from %s too (formation_msgs/TeamCommands%s)' % (
            team_cmd, ', pipelined: each acts %d steps after the tick of its stamp' % world.pipeline.delay
            if world.pipeline else ''))

    def on_shutdown():
        loop.shutdown()
        if pacer is not None:
            rospy.loginfo(loop.pacing_summary())
        if on_exit:
            try:
                png.write(path, world.picture())
                rospy.loginfo('Wrote snapshot %s' % path)
            except OSError as e:
                rospy.logerr('Could not write snapshot %s: %s' % (path, e))
    rospy.on_shutdown(on_shutdown)
    loop.start()
    rospy.spin()
