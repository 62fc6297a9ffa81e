"""Unit tests of the one-process robot_nodes' naming (robot_scope) and of the generated agents
launch file (launch_agents.agents_launch_xml)."""
import json
import xml.etree.ElementTree as ET

import pytest

from formation_bringup import robot_scope
from formation_bringup.launch_agents import agents_launch_xml


def test_names_are_the_separate_nodes_names_resolved_in_the_agent_namespace():
    assert robot_scope.topic_names('turtle2', 'pose_conv') == {'pose': '/turtle2/pose',
                                                               'robot_pose': '/turtle2/robot_pose'}
    assert robot_scope.topic_names('turtle2', 'first_turn_then_move') == {
        'robot_pose': '/turtle2/robot_pose', 'goal': '/turtle2/goal', 'cmd_vel': '/turtle2/cmd_vel'}
    assert robot_scope.service_names('turtle2', 'first_turn_then_move') == {
        'set_enabled': '/turtle2/first_turn_then_move/set_enabled'}
    assert robot_scope.private_prefix('turtle0', 'pose_conv') == '/turtle0/pose_conv/'


def test_remaps_as_in_agent_launch():
    # lossy:=true: pose_conv's robot_pose only; the controller still reads robot_pose
    assert robot_scope.topic_names('t', 'pose_conv', {'robot_pose': 'robot_pose_sent'})['robot_pose'] == '/t/robot_pose_sent'
    assert robot_scope.topic_names('t', 'first_turn_then_move', {'cmd_vel': 'cmd_vel_wanted'}) == {
        'robot_pose': '/t/robot_pose', 'goal': '/t/goal', 'cmd_vel': '/t/cmd_vel_wanted'}


@pytest.mark.parametrize('remap, words', [
    ({'cmd_vel': 'x'}, 'not a topic of pose_conv'),
    ({'robot_pose': '/global'}, 'not a relative base name'),
    ({'robot_pose': 3}, 'not a relative base name'),
    (['robot_pose'], 'must be a map'),
])
def test_bad_remaps_refused(remap, words):
    problems = robot_scope.check_remap('pose_conv', remap)
    assert len(problems) == 1 and words in problems[0]


def test_agents_checked():
    assert robot_scope.check_agents(['turtle0', 'turtle1']) == []
    assert robot_scope.check_agents([]) and robot_scope.check_agents('turtle0')
    assert 'not a ROS base name' in robot_scope.check_agents(['turtle0', '0bad'])[0]
    assert 'repeated: turtle0' in robot_scope.check_agents(['turtle0', 'turtle0'])[0]


def test_tick_groups():
    rates = {'a': 20.0, 'b': 20.0, 'c': 10.0}
    assert robot_scope.tick_groups(rates, 'shared') == [(20.0, ['a', 'b']), (10.0, ['c'])]
    assert robot_scope.tick_groups(rates, 'per_agent') == [(20.0, ['a']), (20.0, ['b']), (10.0, ['c'])]
    with pytest.raises(ValueError):
        robot_scope.tick_groups(rates, 'nodelet')


def includes(xml):
    root = ET.fromstring(xml)
    return [(inc.get('file'), {a.get('name'): a.get('value') for a in inc.findall('arg')})
            for inc in root.findall('include')]


def test_agents_launch_separate_by_default():
    got = includes(agents_launch_xml(['turtle0', 'turtle1'], 'agent.launch', [('lossy', 'true')], 'robot_nodes.launch'))
    assert got == [('agent.launch', {'agent': 'turtle0', 'lossy': 'true'}),
                   ('agent.launch', {'agent': 'turtle1', 'lossy': 'true'})]


def test_agents_launch_one_process_adds_robot_nodes_once():
    args = [('respawn', 'false'), ('lossy', 'true'), ('drop', '0.2'), ('safety', 'false'), ('one_process', 'true')]
    got = includes(agents_launch_xml(['turtle0', 'turtle1'], 'agent.launch', args, 'robot_nodes.launch'))
    assert [f for f, _ in got] == ['agent.launch', 'agent.launch', 'robot_nodes.launch']
    assert got[0][1]['one_process'] == 'true'
    rn = got[2][1]
    assert json.loads(rn.pop('agents')) == ['turtle0', 'turtle1']
    assert rn == {'respawn': 'false', 'lossy': 'true', 'safety': 'false'}
    with pytest.raises(ValueError):
        agents_launch_xml(['turtle0'], 'agent.launch', [('one_process', 'True')])


def test_robot_processes_split_the_agents_in_order_over_named_robot_nodes():
    agents = ['turtle%d' % k for k in range(7)]
    args = [('safety', 'robot'), ('one_process', 'true'), ('robot_processes', '3')]
    got = includes(agents_launch_xml(agents, 'agent.launch', args, 'robot_nodes.launch'))
    assert [f for f, _ in got] == ['agent.launch'] * 7 + ['robot_nodes.launch'] * 3
    assert all('robot_processes' not in a for _, a in got[:7])          # agent.launch has no such arg
    groups = [json.loads(a.pop('agents')) for _, a in got[7:]]
    assert groups == [agents[:3], agents[3:5], agents[5:]]
    assert [a.get('name') for _, a in got[7:]] == [None, 'robot_nodes_2', 'robot_nodes_3']   # the first keeps robot_nodes
    assert all(a['safety'] == 'robot' for _, a in got[7:])
    # one process, the default: robot_nodes once, with every agent
    one = includes(agents_launch_xml(agents, 'agent.launch', args[:2], 'robot_nodes.launch'))
    assert len(one) == 8 and json.loads(one[7][1]['agents']) == agents and 'name' not in one[7][1]


def test_pose_source_goes_to_robot_nodes_only():
    args = [('safety', 'robot'), ('one_process', 'true'), ('pose_source', 'team_poses')]
    got = includes(agents_launch_xml(['turtle0', 'turtle1'], 'agent.launch', args, 'robot_nodes.launch'))
    assert all('pose_source' not in a for _, a in got[:2])            # agent.launch has no such arg
    assert got[2][0] == 'robot_nodes.launch' and got[2][1]['pose_source'] == 'team_poses'


@pytest.mark.parametrize('value, words', [('0', 'from 1 to the 2 agents'), ('3', 'from 1 to the 2 agents'),
                                          ('two', 'not a whole number'), ('1.5', 'not a whole number')])
def test_bad_robot_processes_refused(value, words):
    with pytest.raises(ValueError, match=words):
        agents_launch_xml(['a', 'b'], 'agent.launch', [('one_process', 'true'), ('robot_processes', value)],
                          'robot_nodes.launch')


def test_agents_launch_xml_includes_each_agent_once():
    xml = agents_launch_xml(['turtle0', 'robot_b'], '/x/agent.launch', [('lossy', 'true')])
    assert xml.count('<include file="/x/agent.launch">') == 2
    assert '<arg name="agent" value="robot_b"/>' in xml and '<arg name="lossy" value="true"/>' in xml
