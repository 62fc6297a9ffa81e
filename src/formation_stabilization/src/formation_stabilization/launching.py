"""Helpers of the launch files, ROS-free: seeded spawn positions and the per-agent launch file.

roslaunch XML cannot loop over a list, so the nodes of each configured agent are started from a
launch file generated at launch time from the configuration's ``agents``.
"""
import json
from xml.sax.saxutils import quoteattr

import numpy as np

from headless_turtlesim.kinematics import WORLD


def spawn_poses(n, seed, world=WORLD, margin=1.0, min_separation=1.0, tries=10000):
    """n poses (x, y, theta) uniform in [margin, world - margin]^2 with random headings, at least
    ``min_separation`` apart where that is possible; the same seed gives the same poses."""
    rng = np.random.default_rng(seed)
    poses = []
    for _ in range(n):
        for attempt in range(tries):
            x, y = rng.uniform(margin, world - margin, 2)
            if all(np.hypot(x - px, y - py) >= min_separation for px, py, _ in poses):
                break
        poses.append((float(x), float(y), float(rng.uniform(-np.pi, np.pi))))
    return poses


def _true(value):
    """roslaunch's reading of a bool arg."""
    return str(value).strip().lower() in ('true', '1')


# the args of robot_nodes.launch that launch_agents passes on (the rest are agent.launch's only)
ROBOT_NODES_ARGS = ('respawn', 'lossy', 'safety')


def agents_launch_xml(agents, agent_launch, args=(), robot_nodes_launch=None, per_agent=None):
    """A launch file that includes ``agent_launch`` once per agent with ``agent:=<name>`` and the
    given extra (name, value) args; ``per_agent`` {name: [(arg, value), ...]} adds args of one
    agent's own (its formation_agent's parameters, in distributed mode). With
    ``one_process:=true`` among the args it also includes ``robot_nodes_launch`` once, for all
    agents (the args of it that are among ``args`` passed on); agent.launch then starts no
    pose_conv or controller of its own."""
    args = list(args)
    lines = ['<launch>']
    for name in agents:
        lines.append('  <include file=%s>' % quoteattr(agent_launch))
        lines.append('    <arg name="agent" value=%s/>' % quoteattr(name))
        for k, v in list(args) + list((per_agent or {}).get(name, ())):
            lines.append('    <arg name=%s value=%s/>' % (quoteattr(k), quoteattr(str(v))))
        lines.append('  </include>')
    if _true(dict(args).get('one_process', 'false')):
        if robot_nodes_launch is None:
            raise ValueError('one_process:=true needs the robot_nodes launch file')
        lines.append('  <include file=%s>' % quoteattr(robot_nodes_launch))
        lines.append('    <arg name="agents" value=%s/>' % quoteattr(json.dumps(list(agents))))
        for k, v in args:
            if k in ROBOT_NODES_ARGS:
                lines.append('    <arg name=%s value=%s/>' % (quoteattr(k), quoteattr(str(v))))
        lines.append('  </include>')
    lines.append('</launch>')
    return '\n'.join(lines) + '\n'
