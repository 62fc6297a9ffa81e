"""launch/machines.launch and robot.launch as roslaunch reads them (no master, no ssh): every
robot's nodes on its own machine with the env-loader, the coordinator on the lab computer, and
each robot given exactly its row of config/default.yaml."""
import os

import pytest
import roslaunch.config   # a dependency (package.xml): missing, the module fails, it is not skipped
import yaml

from formation_stabilization import config, distributed

PKG = os.path.join(os.path.dirname(os.path.abspath(__file__)), '..', '..')
AGENTS = ['turtle0', 'turtle1', 'turtle2', 'turtle3']
# roslaunch resolves every machine's address while it reads the file: loopback ones resolve here
ADDRESSES = ['robot%d:=127.0.0.%d' % (k, k + 2) for k in range(4)]


def load(launch, args=()):
    import sys
    argv = sys.argv
    sys.argv = ['roslaunch'] + list(args)    # roslaunch reads name:=value args from sys.argv
    try:
        return roslaunch.config.load_config_default([os.path.join(PKG, 'launch', launch)], None, verbose=False)
    finally:
        sys.argv = argv


def test_each_robot_on_its_own_machine():
    cfg = load('machines.launch', ADDRESSES + ['user:=bot'])
    nodes = {n.namespace + n.name: n for n in cfg.nodes}
    assert nodes['/formation_stabilization'].machine_name == 'lab'
    assert nodes['/formation_stabilization'].type == 'formation_coordinator'
    for a in AGENTS:
        for node in ('pose_conv', 'first_turn_then_move', 'formation_agent'):
            assert nodes['/%s/%s' % (a, node)].machine_name == a
        m = cfg.machines[a]
        assert m.env_loader.endswith('scripts/robot_env.sh') and os.access(m.env_loader, os.X_OK)
        assert m.user == 'bot'
    assert cfg.machines['turtle2'].address == '127.0.0.4'
    assert len([n for n in cfg.nodes if n.type == 'formation_stabilization_node']) == 0


def test_each_robot_gets_exactly_its_row():
    with open(os.path.join(PKG, 'config', 'default.yaml')) as f:
        rows = distributed.agent_params(config.from_params(yaml.safe_load(f), dim=2))
    cfg = load('machines.launch', ADDRESSES)
    for a in AGENTS:
        got = {k: v.value for k, v in cfg.params.items() if k.startswith('/%s/formation_agent/neighbours/' % a)}
        want = {'/%s/formation_agent/neighbours/%s' % (a, j): w for j, w in rows[a]['neighbours'].items()}
        assert got == pytest.approx(want, abs=1e-12)
        assert cfg.params['/%s/formation_agent/h' % a].value == rows[a]['h']
        remaps = dict(next(n for n in cfg.nodes if n.namespace == '/%s/' % a and n.name == 'formation_agent').remap_args)
        assert remaps['active_formation'] == '/formation_stabilization/active_formation'


def test_robot_launch_takes_the_namespace_from_outside():
    cfg = load('robot.launch', ['neighbours:={turtle1: 0.5, turtle2: 0.5}', 'jitter:=0.2'])
    names = sorted(n.namespace + n.name for n in cfg.nodes)
    assert names == ['/first_turn_then_move', '/formation_agent', '/pose_conv', '/safety_filter']   # ROS_NAMESPACE prefixes them
    assert cfg.params['/formation_agent/neighbours/turtle2'].value == 0.5
    assert cfg.params['/formation_agent/jitter'].value == 0.2
