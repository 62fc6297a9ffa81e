"""Whether the robot_poses of a period travel in one /robot_poses, and the commands of a tick in
one /team_cmd_vel, is decided in formation.launch only: the topic it gives the formation node and
the emergency stop (the simulator) is the one launch_agents passes on to robot_nodes.launch,
whatever the launch args (as roslaunch reads them, no master)."""
import os
import shlex
import sys
import xml.etree.ElementTree as ET

import pytest
import roslaunch.config

from formation_bringup.launch_agents import agents_launch_xml

LAUNCH = os.path.join(os.path.dirname(os.path.abspath(__file__)), '..', '..', 'launch')
AGENTS = ['turtle0', 'turtle1', 'turtle2', 'turtle3']


def load(args):
    argv = sys.argv
    sys.argv = ['roslaunch'] + list(args)
    try:
        return roslaunch.config.load_config_default([os.path.join(LAUNCH, 'formation.launch')], None,
                                                    verbose=False)
    finally:
        sys.argv = argv


def robot_nodes_batches(cfg, arg='robot_poses'):
    """robot_nodes.launch's ``arg`` in the launch launch_agents writes from its node's args (None:
    no robot_nodes, separate nodes)."""
    agents = [n for n in cfg.nodes if n.name == 'agents'][0]
    argv = shlex.split(agents.args)
    assert argv[0] == '--sim'
    args = [tuple(a.split(':=', 1)) for a in argv[3:]]
    xml = agents_launch_xml(AGENTS, 'agent.launch', args, 'robot_nodes.launch')
    found = [inc for inc in ET.fromstring(xml).findall('include') if inc.get('file') == 'robot_nodes.launch']
    if not found:
        return None
    got = {a.get('name'): a.get('value') for a in found[0].findall('arg')}
    assert arg not in [a.get('name') for inc in ET.fromstring(xml).findall('include')
                       if inc.get('file') == 'agent.launch' for a in inc.findall('arg')]
    return got.get(arg)


@pytest.mark.parametrize('args, batch', [
    (['one_process:=true'], '/robot_poses'),
    (['one_process:=true', 'safety:=false'], '/robot_poses'),
    (['one_process:=true', 'lossy:=true'], ''),              # a lossy_relay sits in each robot_pose
    (['one_process:=true', 'pose_source:=pose'], ''),       # the hosted pose_convs fed one by one
    (['one_process:=true', 'sim:=none', 'localization:=/vrpn_client_node/{agent}/pose'], ''),
    (['one_process:=false'], None),
])
def test_the_formation_node_reads_what_robot_nodes_publishes(args, batch):
    cfg = load(args)
    params = {k: p.value for k, p in cfg.params.items()}
    assert robot_nodes_batches(cfg) == batch
    assert params['/formation_stabilization/robot_poses'] == (batch or '')
    assert params['/emergency_stop/robot_poses'] == (batch or '')


@pytest.mark.parametrize('args, batch', [
    (['one_process:=true'], '/team_cmd_vel'),
    (['one_process:=true', 'safety:=false'], '/team_cmd_vel'),
    (['one_process:=true', 'distributed:=true'], '/team_cmd_vel'),
    (['one_process:=true', 'safety:=central'], ''),        # the central filter publishes cmd_vel
    (['one_process:=true', 'base_cmd_vel:=mobile_base/commands/velocity'], ''),   # a lab's bases
    (['one_process:=false'], None),
])
def test_the_simulator_reads_the_commands_robot_nodes_batches(args, batch):
    cfg = load(args)
    params = {k: p.value for k, p in cfg.params.items()}
    assert robot_nodes_batches(cfg, 'team_cmd_vel') == batch
    assert params['/turtlesim/team_cmd_vel'] == (batch or '')


def test_no_batch_of_commands_without_the_headless_simulator():
    cfg = load(['one_process:=true', 'sim:=none', 'localization:=/vrpn_client_node/{agent}/pose'])
    assert robot_nodes_batches(cfg, 'team_cmd_vel') == ''
    assert '/turtlesim/team_cmd_vel' not in {k for k in cfg.params}
