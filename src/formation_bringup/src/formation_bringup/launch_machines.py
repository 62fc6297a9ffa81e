"""launch_machines: starts every robot's nodes on its own computer (machines.launch).

Reads the formation config and its hosts file (``formation_bringup.hosts``), writes a launch file
with one ``<machine>`` and one robot.launch per agent (its row of the config only), and runs
``roslaunch`` on it, staying its parent as launch_agents does (formation_common.processes.supervise:
signals passed on, nodes it left running stopped when it ends): roslaunch then connects to each robot over ssh, runs the
env-loader there (robot_env.sh: the robot's workspace, its ROS_IP, checked) and starts the nodes.

Usage (machines.launch runs it):
    launch_machines CONFIG.yaml [--hosts HOSTS.yaml] [--env-loader PATH] [name:=value ...]
The name:=value args go to every robot.launch (safety, safety_distance, base, jitter, pose_conv,
respawn, workspace: the config's own workspace wins). Without --hosts, the hosts file is the one
next to the config (X.yaml -> X.hosts.yaml); --env-loader is the robots' robot_env.sh where the
hosts file gives no workspace (default: this workspace's). A config the coordinator would refuse, a hosts file
that does not place every agent, an unknown safety mode or base stop it at once, with the reason.
"""
import os
import sys

import rospkg
import yaml

from formation_bringup import hosts as hostfile
from formation_common.processes import roslaunch_generated
from formation_bringup.launch_agents import SAFETY, base_profiles
from formation_stabilization import config, distributed


def fail(msg, code=1):
    sys.stderr.write('launch_machines: %s\n' % msg)
    sys.exit(code)


def read_yaml(path, what):
    try:
        with open(path) as f:
            return yaml.safe_load(f)
    except (OSError, yaml.YAMLError) as e:
        fail('cannot read the %s %s: %s' % (what, path, e))


def main(argv=None):
    argv = [a for a in (sys.argv[1:] if argv is None else argv) if not a.startswith('__')]  # drop __name:= etc.
    options = {}
    for opt in ('--hosts', '--env-loader'):
        if opt in argv:
            i = argv.index(opt)
            if i + 1 >= len(argv):
                fail('%s needs a value' % opt, 2)
            options[opt] = argv[i + 1] or None
            argv = argv[:i] + argv[i + 2:]
    hosts_file = options.get('--hosts')
    if not argv:
        fail('usage: launch_machines CONFIG.yaml [--hosts HOSTS.yaml] [name:=value ...]', 2)
    path, extra = argv[0], argv[1:]
    args = []
    for a in extra:
        if ':=' not in a:
            fail('argument %r is not name:=value' % a, 2)
        args.append(tuple(a.split(':=', 1)))
    given = dict(args)
    if given.get('safety', 'robot').lower() not in SAFETY:
        fail('unknown safety:=%s (known: robot, central, false; true is robot)' % given['safety'], 2)
    if given.get('base', 'ideal') not in base_profiles():
        fail('unknown base:=%s (known: %s)' % (given['base'], ', '.join(base_profiles())), 2)
    try:
        cfg = config.from_params(read_yaml(path, 'formation config'), dim=distributed.DIM)
    except config.ConfigError as e:
        fail('the formation config %s is refused: %s' % (path, e))
    hosts_file = hosts_file or hostfile.hosts_path(path)
    if not os.path.exists(hosts_file):
        fail('no hosts file %s: machines.launch needs one host per agent (hosts:=FILE, or a '
             'FILE.hosts.yaml next to the config; see formation_bringup/config/default.hosts.yaml)' % hosts_file)
    try:
        hosts = hostfile.parse(read_yaml(hosts_file, 'hosts file'), cfg.agents, hosts_file)
    except hostfile.HostsError as e:
        fail(str(e))
    pkg = rospkg.RosPack().get_path('formation_bringup')
    xml = hostfile.machines_launch_xml(cfg.agents, distributed.agent_params(cfg), hosts,
                                       os.path.join(pkg, 'launch', 'robot.launch'),
                                       options.get('--env-loader') or os.path.join(pkg, 'scripts', 'robot_env.sh'),
                                       args)
    for name in cfg.agents:
        h = hosts[name]
        sys.stdout.write('launch_machines: %s on %s%s\n' % (name, (h['user'] + '@') if h['user'] else '', h['address']))
    sys.stdout.flush()
    sys.exit(roslaunch_generated(xml, 'machines'))
