"""The machine layout of a team: which computer each agent's nodes run on (no ROS imports).

A hosts file sits next to the formation config (``default.yaml`` -> ``default.hosts.yaml``)::

    user: turtlebot                  # the ssh user of every robot (optional)
    workspace: /home/turtlebot/ws    # the catkin workspace on every robot (optional)
    hosts:                           # one entry per agent of the config
      turtle0: {address: tb0.local}
      turtle1: {address: 10.0.0.11, user: lab, workspace: /opt/ws, ros_ip: 10.0.0.11}

Per host: ``address`` (required: what the lab's ssh connects to), and optionally ``user``,
``workspace`` (the robot's own path of this workspace; default: the lab's path, the same layout
on every computer), ``ros_ip`` (the address the robot's nodes advertise; default: the robot's
own first address), ``ssh_port`` and ``timeout`` (s the lab waits for the robot's roslaunch to
register, roslaunch's ``<machine timeout>``), and the robot's own topics, robot.launch's args of
the same names over machines.launch's for every robot: ``localization`` (its motion capture's
PoseStamped topic) and ``base_cmd_vel`` (its base's velocity topic, relative to its namespace;
a TurtleBot 2's ``mobile_base/commands/velocity``). ``machines_launch_xml`` turns it, with the config,
into the launch file that runs every robot's nodes on its host (roslaunch XML cannot loop).
"""
import ipaddress
import os

from xml.sax.saxutils import quoteattr

HOST_KEYS = ('address', 'user', 'workspace', 'ros_ip', 'ssh_port', 'timeout', 'localization', 'base_cmd_vel')
# the keys that are robot.launch args of that robot alone (over machines.launch's own for all)
ROBOT_ARGS = ('localization', 'base_cmd_vel')
TOP_KEYS = ('user', 'workspace', 'hosts')
# the env-loader as seen from a workspace's root (the source layout; an install space's is
# <prefix>/lib/formation_bringup/robot_env.sh, given as env_loader to machines_launch_xml)
ENV_LOADER = os.path.join('src', 'formation_bringup', 'scripts', 'robot_env.sh')


class HostsError(ValueError):
    """A hosts file that cannot place the team: the message names the file, agent and key."""


def hosts_path(config_path):
    """The hosts file next to a formation config: ``X.yaml`` -> ``X.hosts.yaml``."""
    stem = config_path[:-5] if config_path.endswith('.yaml') else config_path
    return stem + '.hosts.yaml'


def _text(value, what):
    if not isinstance(value, str) or not value.strip() or any(c.isspace() for c in value):
        raise HostsError('%s must be a non-empty string without spaces, got %r' % (what, value))
    return value


def _ip(value, what):
    _text(value, what)
    try:
        ipaddress.ip_address(value)
    except ValueError:
        raise HostsError('%s must be an IP address (it becomes the robot\'s ROS_IP), got %r' % (what, value))
    return value


def _positive(value, what, integer=False):
    ok = isinstance(value, int) if integer else isinstance(value, (int, float))
    if isinstance(value, bool) or not ok or not value > 0 or value != value or value == float('inf'):
        raise HostsError('%s must be a positive %s, got %r' % (what, 'integer' if integer else 'number', value))
    return value


def parse(data, agents, source='the hosts file'):
    """{agent: {address, user, workspace, ros_ip, ssh_port, timeout}} (None where not given) from
    the hosts file's YAML ``data``, for the config's ``agents``. Refuses (HostsError naming the
    problem) unknown keys, a missing or extra agent, and a bad value."""
    if not isinstance(data, dict):
        raise HostsError('%s must be a YAML map with a "hosts" map of agent: {address: ...}, got %r'
                         % (source, type(data).__name__))
    unknown = sorted(set(data) - set(TOP_KEYS))
    if unknown:
        raise HostsError('%s: unknown key(s) %s (known: %s)' % (source, ', '.join(map(str, unknown)), ', '.join(TOP_KEYS)))
    hosts = data.get('hosts')
    if not isinstance(hosts, dict) or not hosts:
        raise HostsError('%s: "hosts" must be a non-empty map of agent: {address: ...}, got %r' % (source, hosts))
    missing = [a for a in agents if a not in hosts]
    if missing:
        raise HostsError('%s has no host for agent(s) %s: every agent of the config needs one'
                         % (source, ', '.join(missing)))
    extra = sorted(str(a) for a in hosts if a not in agents)
    if extra:
        raise HostsError('%s names agent(s) %s that the config does not have (its agents: %s)'
                         % (source, ', '.join(extra), ', '.join(agents)))
    default_user = None if data.get('user') is None else _text(data['user'], '%s: user' % source)
    default_ws = None if data.get('workspace') is None else _text(data['workspace'], '%s: workspace' % source)
    out = {}
    for a in agents:
        h = hosts[a]
        if isinstance(h, str):
            h = {'address': h}
        if not isinstance(h, dict):
            raise HostsError('%s: host of %s must be a map {address: ...} or an address, got %r' % (source, a, h))
        bad = sorted(set(h) - set(HOST_KEYS))
        if bad:
            raise HostsError('%s: host of %s has unknown key(s) %s (known: %s)'
                             % (source, a, ', '.join(map(str, bad)), ', '.join(HOST_KEYS)))
        if 'address' not in h:
            raise HostsError('%s: host of %s has no address' % (source, a))
        what = '%s: %s.%%s' % (source, a)
        ws = h.get('workspace', default_ws)
        if ws is not None and not _text(ws, what % 'workspace').startswith('/'):
            raise HostsError('%s must be an absolute path, got %r' % (what % 'workspace', ws))
        out[a] = {'address': _text(h['address'], what % 'address'),
                  'user': _text(h['user'], what % 'user') if h.get('user') is not None else default_user,
                  'workspace': ws,
                  'ros_ip': _ip(h['ros_ip'], what % 'ros_ip') if h.get('ros_ip') is not None else None,
                  'ssh_port': _positive(h['ssh_port'], what % 'ssh_port', True) if h.get('ssh_port') is not None else None,
                  'timeout': _positive(h['timeout'], what % 'timeout') if h.get('timeout') is not None else None}
        for key in ROBOT_ARGS:
            if h.get(key) is not None:
                topic = _text(h[key], what % key)
                if any(c.isspace() for c in topic) or topic.startswith('~'):
                    raise HostsError('%s must be a topic name, got %r' % (what % key, topic))
                out[a][key] = topic
    return out


def env_loader(host, lab_env_loader):
    """The env-loader command of one host's <machine>: the robot's own robot_env.sh (in its
    workspace, else the lab's path) with the robot's name, workspace and ROS_IP as arguments:
    roslaunch runs ``ENV_LOADER roslaunch ...`` over ssh, as one shell command line."""
    path = os.path.join(host['workspace'], ENV_LOADER) if host['workspace'] else lab_env_loader
    words = [path, '--robot', host['name']]
    if host['workspace']:
        words += ['--ws', host['workspace']]
    if host['ros_ip']:
        words += ['--ros-ip', host['ros_ip']]
    return ' '.join(words)


def machines_launch_xml(agents, rows, hosts, robot_launch, lab_env_loader, args=()):
    """The launch file of every robot's nodes on its own host: per agent, a <group ns=agent> with
    its <machine> (the default inside the group) and robot.launch given the agent's row of the
    config (``rows``: distributed.agent_params) and the ``args`` (name, value) common to all."""
    lines = ['<launch>']
    for name in agents:
        h = dict(hosts[name], name=name)
        row = rows[name]
        attrs = [('name', name), ('address', h['address']), ('env-loader', env_loader(h, lab_env_loader))]
        for key, attr in (('user', 'user'), ('ssh_port', 'ssh-port'), ('timeout', 'timeout')):
            if h[key] is not None:
                attrs.append((attr, str(h[key])))
        attrs.append(('default', 'true'))
        lines.append('  <group ns=%s>' % quoteattr(name))
        lines.append('    <machine %s/>' % ' '.join('%s=%s' % (k, quoteattr(v)) for k, v in attrs))
        lines.append('    <include file=%s>' % quoteattr(robot_launch))
        own = [('agent', name),
               ('neighbours', '{%s}' % ', '.join('%s: %r' % (j, float(w)) for j, w in sorted(row['neighbours'].items()))),
               ('h', repr(float(row['h']))), ('rate', repr(float(row['rate']))),
               ('stale_timeout', repr(float(row['stale_timeout']))), ('frame_id', row['frame_id'])]
        if row.get('workspace') is not None:
            own.append(('workspace', '[%s]' % ', '.join(repr(float(v)) for v in row['workspace'])))
        own += [(k, h[k]) for k in ROBOT_ARGS if h.get(k) is not None]
        given = dict(own)
        for k, v in own + [(k, v) for k, v in args if k not in given]:
            lines.append('      <arg name=%s value=%s/>' % (quoteattr(k), quoteattr(str(v).replace('{agent}', name))))
        lines.append('    </include>')
        lines.append('  </group>')
    lines.append('</launch>')
    return '\n'.join(lines) + '\n'
