"""localization:= and base_cmd_vel:= in the launch files, as roslaunch reads them (no master):
a lab robot's motion-capture topic is relayed to robot_pose in place of pose_conv, and the last
layer before the base (its own filter, or its controller without one; a relay with the central
filter) publishes on the base's own velocity topic; {agent} becomes each robot's name, and a
hosts file may give each robot its own."""
import os
import sys

import pytest
import roslaunch.config

from formation_bringup import hosts as hosts_mod
from formation_bringup.launch_agents import agents_launch_xml

PKG = os.path.join(os.path.dirname(os.path.abspath(__file__)), '..', '..')
LAUNCH = os.path.join(PKG, 'launch')
WORKSPACE = 'workspace:=[0.0, 0.0, 11.088889, 11.088889]'
MOCAP = '/vrpn_client_node/{agent}/pose'
KOBUKI = 'mobile_base/commands/velocity'


def load(path, args=()):
    argv = sys.argv
    sys.argv = ['roslaunch'] + list(args)
    try:
        return roslaunch.config.load_config_default([path], None, verbose=False)
    finally:
        sys.argv = argv


def nodes(cfg):
    """{namespace + name: node} of a loaded launch."""
    return {n.namespace + n.name: n for n in cfg.nodes}


def remapped(node, name):
    """Where ``node`` has ``name`` remapped to (None: not remapped)."""
    return dict(node.remap_args).get(name)


@pytest.mark.parametrize('safety', ['robot', 'false', 'central'])
def test_agent_launch_relays_the_localization_and_drives_the_base_topic(safety):
    cfg = load(os.path.join(LAUNCH, 'agent.launch'), ['agent:=turtle0', WORKSPACE, 'safety:=' + safety,
                                                      'localization:=/vrpn_client_node/turtle0/pose',
                                                      'base_cmd_vel:=' + KOBUKI])
    n = nodes(cfg)
    assert '/turtle0/pose_conv' not in n
    relay = n['/turtle0/localization_relay']
    assert (relay.package, relay.type) == ('topic_tools', 'relay')
    assert relay.args.split() == ['/vrpn_client_node/turtle0/pose', 'robot_pose']
    ftm = n['/turtle0/first_turn_then_move']
    if safety == 'robot':
        assert remapped(ftm, 'cmd_vel') == 'cmd_vel_wanted'
        assert remapped(n['/turtle0/safety_filter'], 'cmd_vel') == KOBUKI
        assert '/turtle0/base_relay' not in n
    elif safety == 'false':
        assert remapped(ftm, 'cmd_vel') == KOBUKI
    else:
        assert remapped(ftm, 'cmd_vel') == 'cmd_vel_wanted'
        assert n['/turtle0/base_relay'].args.split() == ['cmd_vel', KOBUKI]


def test_agent_launch_defaults_are_the_simulators_topics():
    n = nodes(load(os.path.join(LAUNCH, 'agent.launch'), ['agent:=turtle0', WORKSPACE, 'safety:=robot']))
    assert '/turtle0/pose_conv' in n and '/turtle0/localization_relay' not in n and '/turtle0/base_relay' not in n
    assert remapped(n['/turtle0/safety_filter'], 'cmd_vel') == 'cmd_vel'


def test_robot_launch_replaces_the_agent_field():
    cfg = load(os.path.join(LAUNCH, 'robot.launch'), ['agent:=turtle3', 'neighbours:={turtle1: 1.0}',
                                                      'localization:=' + MOCAP, 'base_cmd_vel:=' + KOBUKI])
    n = nodes(cfg)
    assert '/pose_conv' not in n
    assert n['/localization_relay'].args.split() == ['/vrpn_client_node/turtle3/pose', 'robot_pose']
    assert remapped(n['/safety_filter'], 'cmd_vel') == KOBUKI


def test_one_process_hosts_no_pose_conv_and_filters_onto_the_base_topic():
    cfg = load(os.path.join(LAUNCH, 'robot_nodes.launch'), ['agents:=[turtle0, turtle1]', 'safety:=robot',
                                                            'localization:=' + MOCAP, 'base_cmd_vel:=' + KOBUKI])
    params = {k: p.value for k, p in cfg.params.items()}
    assert params['/robot_nodes/pose_conv'] is False and params['/robot_nodes/base_cmd_vel'] == KOBUKI
    cfg = load(os.path.join(LAUNCH, 'robot_nodes.launch'), ['agents:=[turtle0]', 'safety:=false',
                                                            'base_cmd_vel:=' + KOBUKI])
    params = {k: p.value for k, p in cfg.params.items()}
    assert params['/robot_nodes/pose_conv'] is True
    assert params['/robot_nodes/first_turn_then_move_remap/cmd_vel'] == KOBUKI   # (roslaunch flattens a map)


def test_launch_agents_gives_each_agent_its_own_topic():
    xml = agents_launch_xml(['turtle0', 'turtle1'], 'agent.launch', [('localization', MOCAP), ('safety', 'robot')])
    assert 'value="/vrpn_client_node/turtle0/pose"' in xml and 'value="/vrpn_client_node/turtle1/pose"' in xml
    assert '{agent}' not in xml


def test_a_hosts_file_gives_one_robot_its_own_topics(tmp_path):
    agents = ['turtle0', 'turtle1']
    data = {'hosts': {'turtle0': {'address': '10.0.0.10'},
                      'turtle1': {'address': '10.0.0.11', 'localization': '/optitrack/tb1/pose',
                                  'base_cmd_vel': KOBUKI}}}
    h = hosts_mod.parse(data, agents, 'lab.hosts.yaml')
    rows = {a: dict(neighbours={b: 1.0 for b in agents if b != a}, h=0.25, rate=10.0, stale_timeout=2.0,
                    frame_id='world', workspace=None) for a in agents}
    xml = hosts_mod.machines_launch_xml(agents, rows, h, 'robot.launch', '/ws/robot_env.sh',
                                        args=[('localization', MOCAP), ('base_cmd_vel', 'cmd_vel')])
    t0, t1 = xml.split('<group ns="turtle1">')
    assert 'name="localization" value="/vrpn_client_node/turtle0/pose"' in t0
    assert 'name="base_cmd_vel" value="cmd_vel"' in t0
    assert 'name="localization" value="/optitrack/tb1/pose"' in t1 and t1.count('name="localization"') == 1
    assert 'name="base_cmd_vel" value="%s"' % KOBUKI in t1 and t1.count('name="base_cmd_vel"') == 1


@pytest.mark.parametrize('bad', ['', 'two words', '~private', 3])
def test_a_bad_topic_in_a_hosts_file_is_refused_naming_it(bad):
    with pytest.raises(hosts_mod.HostsError, match=r'lab.hosts.yaml: turtle1\.localization'):
        hosts_mod.parse({'hosts': {'turtle0': '10.0.0.10', 'turtle1': {'address': '10.0.0.11', 'localization': bad}}},
                        ['turtle0', 'turtle1'], 'lab.hosts.yaml')
