"""machines.launch, launch_machines and robot.launch as roslaunch reads them (no master, no ssh):
the lab's nodes on the lab computer, launch_machines given the config and the hosts file, and the
launch file launch_machines writes: every robot's nodes on its own machine with the env-loader,
each robot given exactly its row of the config. make test-hosts runs it for real."""
import os
import sys

import pytest
import roslaunch.config   # a dependency (package.xml): missing, the module fails, it is not skipped
import yaml

from formation_bringup import hosts as hostfile
from formation_bringup import launch_machines
from formation_common import processes
from formation_stabilization import config, distributed

PKG = os.path.join(os.path.dirname(os.path.abspath(__file__)), '..', '..')
DEFAULT = os.path.join(PKG, 'config', 'default.yaml')
EIGHT = os.path.join(PKG, 'config', 'eight.yaml')
AGENTS = ['turtle0', 'turtle1', 'turtle2', 'turtle3']


def load(launch, args=()):
    argv = sys.argv
    sys.argv = ['roslaunch'] + list(args)    # roslaunch reads name:=value args from sys.argv
    try:
        return roslaunch.config.load_config_default([launch], None, verbose=False)
    finally:
        sys.argv = argv


def rows(path):
    with open(path) as f:
        cfg = config.from_params(yaml.safe_load(f), dim=2)
    return cfg.agents, distributed.agent_params(cfg)


def generated(tmp_path, path=DEFAULT, hosts=None, args=()):
    """The launch file launch_machines writes for a config, loaded by roslaunch. roslaunch
    resolves every machine's address while it reads the file: loopback ones resolve here."""
    agents, r = rows(path)
    hosts = hosts or {'user': 'bot', 'hosts': {a: {'address': '127.0.0.%d' % (k + 2)} for k, a in enumerate(agents)}}
    parsed = hostfile.parse(hosts, agents)
    xml = hostfile.machines_launch_xml(agents, r, parsed, os.path.join(PKG, 'launch', 'robot.launch'),
                                       os.path.join(PKG, 'scripts', 'robot_env.sh'), args)
    out = tmp_path / 'machines-generated.launch'
    out.write_text(xml)
    return load(str(out)), agents, r


def test_machines_launch_runs_the_lab_side_and_launch_machines():
    cfg = load(os.path.join(PKG, 'launch', 'machines.launch'), ['hosts:=/x/team.hosts.yaml', 'safety:=true'])
    nodes = {n.namespace + n.name: n for n in cfg.nodes}
    assert nodes['/formation_stabilization'].type == 'formation_coordinator'
    assert nodes['/team_poses'].type == 'team_poses'      # the robots' filters' neighbours
    m = nodes['/machines']
    assert m.type == 'launch_machines' and m.required
    assert "--hosts '/x/team.hosts.yaml'" in m.args and 'safety:=robot' in m.args
    assert not [n for n in cfg.nodes if n.type in ('formation_stabilization_node', 'turtlesim_node')]
    assert cfg.params['/use_sim_time'].value is False


def test_machines_launch_with_the_simulator_on_the_lab_computer():
    cfg = load(os.path.join(PKG, 'launch', 'machines.launch'), ['sim:=headless'])
    nodes = {n.namespace + n.name: n for n in cfg.nodes}
    assert nodes['/turtlesim'].type == 'turtlesim_node'
    assert cfg.params['/turtlesim/pace'].value == 0.0      # the world does not wait for other hosts
    assert cfg.params['/turtlesim/team_poses_rate'].value > 0
    assert cfg.params['/use_sim_time'].value is True
    assert nodes['/formation_stabilization'].type == 'formation_coordinator'
    assert '/agents' not in nodes                           # no robot-side nodes on the lab computer


def test_each_robot_on_its_own_machine(tmp_path):
    cfg, agents, _ = generated(tmp_path)
    assert agents == AGENTS
    nodes = {n.namespace + n.name: n for n in cfg.nodes}
    for k, a in enumerate(AGENTS):
        for node in ('pose_conv', 'first_turn_then_move', 'safety_filter', 'formation_agent'):
            assert nodes['/%s/%s' % (a, node)].machine_name == a
        m = cfg.machines[a]
        assert m.address == '127.0.0.%d' % (k + 2) and m.user == 'bot'
        loader = m.env_loader.split()
        assert loader[0].endswith('scripts/robot_env.sh') and os.access(loader[0], os.X_OK)
        assert loader[1:] == ['--robot', a]


def test_each_robot_gets_exactly_its_row(tmp_path):
    cfg, agents, r = generated(tmp_path, EIGHT)
    for a in agents:
        got = {k: v.value for k, v in cfg.params.items() if k.startswith('/%s/formation_agent/neighbours/' % a)}
        want = {'/%s/formation_agent/neighbours/%s' % (a, j): w for j, w in r[a]['neighbours'].items()}
        assert got == pytest.approx(want, abs=1e-12)
        assert cfg.params['/%s/formation_agent/h' % a].value == r[a]['h'] == 0.5
        assert cfg.params['/%s/formation_agent/workspace' % a].value == pytest.approx(r[a]['workspace'])
        remaps = dict(next(n for n in cfg.nodes if n.namespace == '/%s/' % a and n.name == 'formation_agent').remap_args)
        assert remaps['active_formation'] == '/formation_stabilization/active_formation'


def test_a_host_with_its_own_workspace_and_address(tmp_path):
    hosts = {'user': 'bot', 'hosts': {a: {'address': '127.0.0.%d' % (k + 2)} for k, a in enumerate(AGENTS)}}
    hosts['hosts']['turtle1'] = {'address': '127.0.0.9', 'user': 'lab', 'workspace': '/opt/ws', 'ros_ip': '10.0.0.9',
                                 'ssh_port': 2222, 'timeout': 30}
    cfg, _, _ = generated(tmp_path, hosts=hosts, args=[('safety', 'false'), ('base', 'turtlebot3')])
    m = cfg.machines['turtle1']
    assert m.env_loader.split() == ['/opt/ws/src/formation_bringup/scripts/robot_env.sh', '--robot', 'turtle1',
                                    '--ws', '/opt/ws', '--ros-ip', '10.0.0.9']
    assert (m.user, m.ssh_port, m.timeout) == ('lab', 2222, 30.0)
    names = {n.namespace + n.name for n in cfg.nodes}
    assert '/turtle1/safety_filter' not in names                 # safety:=false given to every robot
    assert cfg.params['/turtle1/first_turn_then_move/max_linear'].value == 0.2   # the base's caps


@pytest.mark.parametrize('data, says', [
    ({'hosts': {'turtle0': 'a', 'turtle1': 'b', 'turtle2': 'c'}}, 'no host for agent(s) turtle3'),
    ({'hosts': {a: 'h' for a in AGENTS + ['turtle9']}}, 'turtle9 that the config does not have'),
    ({'hosts': {a: 'h' for a in AGENTS}, 'users': 'x'}, "unknown key(s) users"),
    ({'hosts': dict({a: 'h' for a in AGENTS}, turtle2={'adress': 'h'})}, 'turtle2 has unknown key(s) adress'),
    ({'hosts': dict({a: 'h' for a in AGENTS}, turtle2={'user': 'u'})}, 'turtle2 has no address'),
    ({'hosts': dict({a: 'h' for a in AGENTS}, turtle2={'address': 'h', 'ros_ip': 'tb2.local'})}, 'turtle2.ros_ip must be an IP'),
    ({'hosts': dict({a: 'h' for a in AGENTS}, turtle2={'address': 'h', 'workspace': 'ws'})}, 'turtle2.workspace must be an absolute'),
    ({'hosts': dict({a: 'h' for a in AGENTS}, turtle2={'address': 'h', 'ssh_port': 0})}, 'turtle2.ssh_port must be a positive'),
    ({'hosts': dict({a: 'h' for a in AGENTS}, turtle2={'address': 'h', 'timeout': 'x'})}, 'turtle2.timeout must be a positive'),
    ({'hosts': dict({a: 'h' for a in AGENTS}, turtle2={'address': 'two words'})}, 'turtle2.address must be a non-empty'),
    ({'hosts': []}, '"hosts" must be a non-empty map'),
    ([1, 2], 'must be a YAML map'),
])
def test_a_bad_hosts_file_is_refused_with_the_reason(data, says):
    with pytest.raises(hostfile.HostsError) as e:
        hostfile.parse(data, AGENTS, 'team.hosts.yaml')
    assert says in str(e.value) and 'team.hosts.yaml' in str(e.value)


def test_the_hosts_file_is_next_to_the_config():
    assert hostfile.hosts_path('/a/b/team.yaml') == '/a/b/team.hosts.yaml'
    assert os.path.exists(hostfile.hosts_path(DEFAULT))
    with open(hostfile.hosts_path(DEFAULT)) as f:
        assert sorted(hostfile.parse(yaml.safe_load(f), AGENTS)) == AGENTS


def run_launch_machines(*args):
    """launch_machines' exit code and message, where it stops before roslaunch."""
    p = processes.run([sys.executable, '-c', 'from formation_bringup.launch_machines import main; main()'] + list(args),
                      timeout=60, capture_output=True, text=True)
    return p.returncode, p.stderr


def test_launch_machines_refuses_what_cannot_run(tmp_path):
    team = tmp_path / 'team.yaml'
    team.write_text(open(DEFAULT).read())
    code, err = run_launch_machines(str(team))
    assert code == 1 and 'no hosts file %s' % (tmp_path / 'team.hosts.yaml') in err
    (tmp_path / 'team.hosts.yaml').write_text('hosts: {turtle0: a}\n')
    code, err = run_launch_machines(str(team))
    assert code == 1 and 'no host for agent(s) turtle1, turtle2, turtle3' in err
    code, err = run_launch_machines(DEFAULT, 'safety:=maybe')
    assert code == 2 and 'unknown safety:=maybe' in err
    code, err = run_launch_machines(DEFAULT, 'base:=roomba')
    assert code == 2 and 'unknown base:=roomba' in err
    bad = tmp_path / 'bad.yaml'
    bad.write_text(open(DEFAULT).read().replace('h: 0.25', 'h: 2.5'))
    code, err = run_launch_machines(str(bad), '--hosts', hostfile.hosts_path(DEFAULT))
    assert code == 1 and 'is refused' in err and 'h' in err
    assert launch_machines.__doc__


def test_robot_launch_takes_the_namespace_from_outside():
    cfg = load(os.path.join(PKG, 'launch', 'robot.launch'), ['neighbours:={turtle1: 0.5, turtle2: 0.5}', 'jitter:=0.2'])
    names = sorted(n.namespace + n.name for n in cfg.nodes)
    assert names == ['/first_turn_then_move', '/formation_agent', '/pose_conv', '/safety_filter']   # ROS_NAMESPACE prefixes them
    assert cfg.params['/formation_agent/neighbours/turtle2'].value == 0.5
    assert cfg.params['/formation_agent/jitter'].value == 0.2
