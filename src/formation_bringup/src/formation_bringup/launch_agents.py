"""launch_agents: starts one set of robot-side nodes per configured agent.

roslaunch XML cannot loop over the configuration's list of agents, so this program reads the
formation config (YAML), writes a launch file that includes ``agent.launch`` once per agent,
and runs ``roslaunch`` on it. roslaunch then owns those nodes: respawn, output and a clean stop
on Ctrl-C (the parent roslaunch's SIGINT reaches this process, which passes it on). This process
stays roslaunch's parent (formation_common.processes.supervise) and stops any node roslaunch left
running when it ended: roslaunch stopped while it is still starting nodes (the formation node
refusing its configuration at once, or a Ctrl-C during start-up) can leave some without a launch.

Usage (from a launch file): launch_agents [--sim headless|turtlesim|none] CONFIG.yaml [name:=value ...]
each name:=value is passed on to every agent.launch include (``workspace:=`` replaced by the
config's own workspace when it has one);
one_process:=true also includes robot_nodes.launch once: one process for every agent's
pose_conv and first_turn_then_move; with robot_processes:=N too (default 1), N times, the
agents split in order into N groups as equal as can be (nodes robot_nodes, robot_nodes_2, ...):
a large team's robot side on several cores (robot_processes is not passed to agent.launch,
nor pose_source, robot_nodes' ~pose_source: pose or team_poses, which needs --sim headless,
nor robot_poses, team_cmd_vel and team_goals, robot_nodes' ~robot_poses, ~team_cmd_vel and
~team_goals: the topics of its batch of robot_poses, of its commands and of the formation node's
answers, or empty). --sim, safety:= and base:= are checked here, so that a
launch file given an unknown simulator, safety mode or base, or sim:=turtlesim where turtlesim is not
installed, stops at once with a message saying so.
"""
import json
import os
import sys

import rospkg
import yaml
from xml.sax.saxutils import quoteattr

from formation_common import params as checks
from formation_common.processes import roslaunch_generated
from formation_bringup.robot_scope import POSE_SOURCES
from formation_stabilization import config, distributed

SIMULATORS = ('headless', 'turtlesim', 'none')   # none: the robots' own localization and bases
SAFETY = ('robot', 'central', 'false', 'true', '1', '0')   # safety:= as the launch files read it


def agent_params_args(cfg):
    """distributed:=true: {agent: [('agent_params', its formation_agent parameters as YAML)]},
    each agent's row of the config only. A config that the formation coordinator will refuse
    gives none: the coordinator then stops the launch with the reason."""
    try:
        rows = distributed.agent_params(config.from_params(cfg, dim=distributed.DIM))
    except config.ConfigError:
        return None
    return {name: [('agent_params', yaml.safe_dump(row, default_flow_style=True).strip())]
            for name, row in rows.items()}


def _true(value):
    """roslaunch's reading of a bool arg."""
    return str(value).strip().lower() in ('true', '1')


# the args of robot_nodes.launch that launch_agents passes on (the rest are agent.launch's only)
ROBOT_NODES_ARGS = ('respawn', 'lossy', 'safety', 'localization', 'base_cmd_vel', 'pose_source', 'robot_poses',
                    'team_cmd_vel', 'team_goals')
# robot_nodes.launch's args only, not agent.launch's
ROBOT_NODES_ONLY = ('robot_processes', 'pose_source', 'robot_poses', 'team_cmd_vel', 'team_goals')
# {agent} in an arg's value is replaced by the agent's name (localization:=/vrpn_client_node/{agent}/pose)
AGENT_FIELD = '{agent}'


def robot_processes(value, agents):
    """The number of robot_nodes processes from robot_processes:=VALUE, or a message naming the
    problem (a whole number from 1 to the number of agents)."""
    try:
        k = int(str(value).strip())
    except ValueError:
        return None, 'robot_processes:=%s is not a whole number' % value
    if not 1 <= k <= len(agents):
        return None, 'robot_processes:=%d must be from 1 to the %d agents' % (k, len(agents))
    return k, None


def split(agents, k):
    """``agents`` in order in ``k`` groups whose sizes differ by at most one."""
    q, r = divmod(len(agents), k)
    out, at = [], 0
    for g in range(k):
        size = q + (1 if g < r else 0)
        out.append(list(agents[at:at + size]))
        at += size
    return out


def agents_launch_xml(agents, agent_launch, args=(), robot_nodes_launch=None, per_agent=None):
    """A launch file that includes ``agent_launch`` once per agent with ``agent:=<name>`` and the
    given extra (name, value) args; ``per_agent`` {name: [(arg, value), ...]} adds args of one
    agent's own (its formation_agent's parameters, in distributed mode). With
    ``one_process:=true`` among the args it also includes ``robot_nodes_launch`` once, for all
    agents (the args of it that are among ``args`` passed on); agent.launch then starts no
    pose_conv or controller of its own. ``{agent}`` in an arg's value becomes each agent's name
    (AGENT_FIELD: one localization topic per robot from one pattern)."""
    args = list(args)
    processes = dict(args).get('robot_processes', '1')
    nodes_args = [(k, v) for k, v in args if k in ROBOT_NODES_ARGS]
    args = [(k, v) for k, v in args if k not in ROBOT_NODES_ONLY]
    lines = ['<launch>']
    for name in agents:
        lines.append('  <include file=%s>' % quoteattr(agent_launch))
        lines.append('    <arg name="agent" value=%s/>' % quoteattr(name))
        for k, v in list(args) + list((per_agent or {}).get(name, ())):
            lines.append('    <arg name=%s value=%s/>' % (quoteattr(k), quoteattr(str(v).replace(AGENT_FIELD, name))))
        lines.append('  </include>')
    if _true(dict(args).get('one_process', 'false')):
        if robot_nodes_launch is None:
            raise ValueError('one_process:=true needs the robot_nodes launch file')
        count, problem = robot_processes(processes, agents)
        if problem:
            raise ValueError(problem)
        for g, group in enumerate(split(agents, count)):
            lines.append('  <include file=%s>' % quoteattr(robot_nodes_launch))
            lines.append('    <arg name="agents" value=%s/>' % quoteattr(json.dumps(group)))
            if g:
                lines.append('    <arg name="name" value="robot_nodes_%d"/>' % (g + 1))
            for k, v in nodes_args:
                lines.append('    <arg name=%s value=%s/>' % (quoteattr(k), quoteattr(str(v))))
            lines.append('  </include>')
    lines.append('</launch>')
    return '\n'.join(lines) + '\n'


def node_installed(package, node_type):
    """Whether roslaunch can find node ``node_type`` of ``package`` (this workspace has a
    ``turtlesim`` package of its own, the messages only, so the package alone says nothing)."""
    import roslib.packages
    try:
        return bool(roslib.packages.find_node(package, node_type))
    except rospkg.ResourceNotFound:
        return False


def base_profiles():
    """The base:= names agent.launch knows: its caps files, config/base/NAME.yaml (the profiles
    of headless_turtlesim.bases)."""
    d = os.path.join(rospkg.RosPack().get_path('formation_bringup'), 'config', 'base')
    return sorted(os.path.splitext(f)[0] for f in os.listdir(d) if f.endswith('.yaml'))


def main(argv=None):
    argv = [a for a in (sys.argv[1:] if argv is None else argv) if not a.startswith('__')]  # drop __name:= etc.
    sim = 'headless'
    if len(argv) >= 2 and argv[0] == '--sim':
        sim = argv[1]
        if argv[1] not in SIMULATORS:
            sys.stderr.write('launch_agents: unknown sim:=%s (known: %s)\n' % (argv[1], ', '.join(SIMULATORS)))
            sys.exit(2)
        argv = argv[2:]
    if sim == 'turtlesim' and not node_installed('turtlesim', 'turtlesim_node'):
        # roslaunch would only print that it cannot launch turtlesim_node, and wait for ever
        sys.stderr.write('launch_agents: sim:=turtlesim needs turtlesim\'s turtlesim_node, which is not installed '
                         '(Debian has none; ROS Noetic: ros-noetic-turtlesim); sim:=headless is its drop-in\n')
        sys.exit(2)
    if not argv:
        sys.stderr.write('usage: launch_agents [--sim headless|turtlesim|none] CONFIG.yaml [name:=value ...]\n')
        sys.exit(2)
    path, extra = argv[0], argv[1:]
    try:
        with open(path) as f:
            cfg = yaml.safe_load(f)
        agents = cfg['agents']
    except (OSError, yaml.YAMLError, KeyError, TypeError) as e:
        sys.stderr.write('launch_agents: cannot read the agents of %s: %s\n' % (path, e))
        sys.exit(1)
    if not isinstance(agents, list) or not agents or not all(isinstance(a, str) for a in agents):
        sys.stderr.write('launch_agents: agents in %s must be a non-empty list of names\n' % path)
        sys.exit(1)
    args = []
    for a in extra:
        if ':=' not in a:
            sys.stderr.write('launch_agents: argument %r is not name:=value\n' % a)
            sys.exit(2)
        args.append(tuple(a.split(':=', 1)))
    safety = dict(args).get('safety', 'false')
    if safety.lower() not in SAFETY:
        sys.stderr.write('launch_agents: unknown safety:=%s (known: robot, central, false; true is robot)\n' % safety)
        sys.exit(2)
    pose_source = dict(args).get('pose_source', 'pose')
    if pose_source not in POSE_SOURCES:
        sys.stderr.write('launch_agents: unknown pose_source:=%s (known: %s, auto)\n' % (pose_source, ', '.join(POSE_SOURCES)))
        sys.exit(2)
    if pose_source == 'team_poses' and sim != 'headless':
        sys.stderr.write('launch_agents: pose_source:=team_poses needs sim:=headless (the simulator\'s /team_poses); '
                         'with sim:=%s it is made from the robot poses it would feed\n' % sim)
        sys.exit(2)
    problem = robot_processes(dict(args).get('robot_processes', '1'), agents)[1]
    if problem:
        sys.stderr.write('launch_agents: %s\n' % problem)
        sys.exit(2)
    base = dict(args).get('base', 'ideal')
    bases = base_profiles()
    if base not in bases:
        sys.stderr.write('launch_agents: unknown base:=%s (known: %s)\n' % (base, ', '.join(bases)))
        sys.exit(2)
    # the arena: the config's workspace, else the workspace:= given (the simulator's world)
    if cfg.get('workspace') is not None:
        reason = checks.workspace(cfg['workspace'])
        if reason:
            sys.stderr.write('launch_agents: workspace in %s %s\n' % (path, reason))
            sys.exit(1)
        args = [(k, v) for k, v in args if k != 'workspace'] + [('workspace', json.dumps(cfg['workspace']))]
    distributed_mode = any(k == 'distributed' and v.lower() in ('true', '1') for k, v in args)
    per_agent = agent_params_args(cfg) if distributed_mode else None
    launch_dir = os.path.join(rospkg.RosPack().get_path('formation_bringup'), 'launch')
    agent_launch = os.path.join(launch_dir, 'agent.launch')
    # a node that ignores SIGINT (seen when it comes during a node's start-up on a loaded
    # machine) is escalated in seconds: the parent roslaunch waits for this one
    sys.exit(roslaunch_generated(agents_launch_xml(agents, agent_launch, args,
                                                   os.path.join(launch_dir, 'robot_nodes.launch'), per_agent),
                                 'agents'))
