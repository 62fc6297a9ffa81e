"""base:= in the launch files, as roslaunch reads them (no master): the simulator gets the
profile, and the controllers' and safety filters' caps follow it (config/base/), never above
what the profile's base gives (headless_turtlesim.bases.PROFILES)."""
import os
import sys

import pytest
import roslaunch.config
import yaml

from headless_turtlesim.bases import PROFILES

PKG = os.path.join(os.path.dirname(os.path.abspath(__file__)), '..', '..')
BASE_DIR = os.path.join(PKG, 'config', 'base')
WORKSPACE = 'workspace:=[0.0, 0.0, 11.088889, 11.088889]'


def load(launch, args=()):
    argv = sys.argv
    sys.argv = ['roslaunch'] + list(args)    # roslaunch reads name:=value args from sys.argv
    try:
        cfg = roslaunch.config.load_config_default([os.path.join(PKG, 'launch', launch)], None, verbose=False)
    finally:
        sys.argv = argv
    return {k: p.value for k, p in cfg.params.items()}, cfg


def caps(name):
    with open(os.path.join(BASE_DIR, name + '.yaml')) as f:
        return yaml.safe_load(f)


def test_a_caps_file_per_profile_within_its_base():
    assert sorted(os.path.splitext(f)[0] for f in os.listdir(BASE_DIR)) == sorted(PROFILES)
    for name, fig in PROFILES.items():
        c = caps(name)
        assert set(c) == {'max_linear', 'max_angular'}, name
        assert 0 < c['max_linear'] <= fig['max_linear'] and 0 < c['max_angular'] <= fig['max_angular'], name
    assert caps('ideal') == {'max_linear': 0.5, 'max_angular': 1.5}          # the nodes' own defaults
    assert caps('turtlebot3')['max_linear'] < 0.5                            # a Burger is not asked for 0.5


@pytest.mark.parametrize('base', sorted(PROFILES))
@pytest.mark.parametrize('safety', ['robot', 'false'])
def test_agent_caps_follow_the_base(base, safety):
    params, _ = load('agent.launch', ['agent:=turtle0', WORKSPACE, 'safety:=' + safety, 'base:=' + base])
    if base == 'ideal':
        # nothing loaded: the nodes' own defaults (ideal.yaml's), and a cap set beside the launch
        # stays (robot_names.test sets turtle2's)
        assert not [k for k in params if k.endswith(('/max_linear', '/max_angular'))]
        return
    c = caps(base)
    assert params['/turtle0/first_turn_then_move/max_linear'] == c['max_linear']
    assert params['/turtle0/first_turn_then_move/max_angular'] == c['max_angular']
    if safety == 'robot':
        assert params['/turtle0/safety_filter/max_linear'] == c['max_linear']
        assert params['/turtle0/safety_filter/max_angular'] == c['max_angular']


def test_agent_default_is_ideal():
    params, _ = load('agent.launch', ['agent:=turtle0', WORKSPACE])
    assert '/turtle0/first_turn_then_move/max_linear' not in params    # its own default, 0.5


@pytest.mark.parametrize('base', sorted(PROFILES))
def test_formation_launch_passes_the_base(base):
    params, cfg = load('formation.launch', ['base:=' + base, 'safety:=central', 'seed:=3'])
    assert params['/turtlesim/base'] == base
    assert params.get('/turtlesim/noise_seed') == (None if base == 'ideal' else 3)
    assert params.get('/safety_filter/max_linear') == (None if base == 'ideal' else caps(base)['max_linear'])
    agents = [n for n in cfg.nodes if n.name == 'agents'][0]
    assert 'base:=%s' % base in agents.args


def test_formation_launch_default_is_ideal():
    params, _ = load('formation.launch')
    assert params['/turtlesim/base'] == 'ideal' and '/turtlesim/noise_seed' not in params


def test_robot_launch_caps_follow_the_base():
    params, _ = load('robot.launch', ['neighbours:={turtle1: 1.0}', 'base:=turtlebot3'])
    assert params['/first_turn_then_move/max_linear'] == 0.2
    assert params['/safety_filter/max_linear'] == 0.2


def test_launch_agents_refuses_an_unknown_base(capsys):
    from formation_bringup import launch_agents
    assert launch_agents.base_profiles() == sorted(PROFILES)
    with pytest.raises(SystemExit) as e:
        launch_agents.main([os.path.join(PKG, 'config', 'default.yaml'), 'base:=turtlebot4'])
    assert e.value.code == 2
    assert 'unknown base:=turtlebot4 (known: ideal, turtlebot2, turtlebot3)' in capsys.readouterr().err


def test_launch_agents_refuses_sim_turtlesim_without_turtlesim(capsys, monkeypatch):
    from formation_bringup import launch_agents
    monkeypatch.setattr(launch_agents, 'node_installed', lambda package, node: package != 'turtlesim')
    with pytest.raises(SystemExit) as e:
        launch_agents.main(['--sim', 'turtlesim', os.path.join(PKG, 'config', 'default.yaml')])
    assert e.value.code == 2
    assert "sim:=turtlesim needs turtlesim's turtlesim_node, which is not installed" in capsys.readouterr().err


def test_node_installed_looks_for_the_node_not_the_package():
    from formation_bringup import launch_agents
    assert launch_agents.node_installed('formation_bringup', 'launch_agents')
    assert not launch_agents.node_installed('formation_bringup', 'no_such_node')
    assert not launch_agents.node_installed('no_such_package', 'turtlesim_node')
