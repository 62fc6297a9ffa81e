#!/usr/bin/env python3
"""`make test-hosts`: the distributed mode across hosts, each a Linux network namespace.

One namespace for the lab computer (a bridge, 10.213.0.1) and one per robot (10.213.0.10 + k on a
veth pair to the lab's bridge), each robot with its own sshd (a host key made for the test, in a
test known_hosts; a client key made for the test, in the test's authorized_keys) and its own
hostname. In the lab namespace it runs rostest hosts.test: the master, the headless simulator
(it owns /clock: the robots run on simulated time across the hosts), the coordinator, and every
robot's nodes through machines.launch over ssh, as a lab would (formation_bringup.hosts: the
hosts file written here). hosts_check.py checks the formation, where each node runs and what it
subscribes to, and the faults (a cut link, a bad link, a wrong ROS_IP).

Runs: four robots (the report's config, every fault), then eight (config/eight.yaml: the
formation, the hosts and the subscriptions). Root only. Traffic goes only to loopback and to the
namespaces made here; every namespace, process and key is removed on every exit path.

    tools/test_hosts.py [--robots 4,8] [--keep]      (make test-hosts; results in build/test_results/hosts)
"""
import argparse
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time

import yaml

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
PREFIX = 'fsh-'                 # every namespace of this test (removed at start and end)
NET = '10.213.0.'               # the test's own subnet, only on veths made here
LAB = NET + '1'
CONFIGS = {4: 'default.yaml', 8: 'eight.yaml'}
SEEDS = {4: 1, 8: 5}
OFFLOADS = ('tx', 'off', 'rx', 'off', 'tso', 'off', 'gso', 'off', 'gro', 'off')            # eight.yaml's octagon is reached from seed 5 (its comment)


def run(*cmd, check=True, ns=None, **kw):
    if ns:
        cmd = ('ip', 'netns', 'exec', ns) + cmd
    return subprocess.run(cmd, check=check, **kw)


def robot_ns(k):
    return '%sr%d' % (PREFIX, k)


def remove_namespaces():
    """Every namespace of this test: its processes killed, then the namespace deleted."""
    out = subprocess.run(['ip', 'netns', 'list'], capture_output=True, text=True).stdout
    for line in out.splitlines():
        name = line.split()[0] if line.split() else ''
        if not name.startswith(PREFIX):
            continue
        pids = subprocess.run(['ip', 'netns', 'pids', name], capture_output=True, text=True).stdout.split()
        for sig in (signal.SIGTERM, signal.SIGKILL):
            for pid in pids:
                try:
                    os.kill(int(pid), sig)
                except (ProcessLookupError, ValueError):
                    pass
            if sig == signal.SIGTERM and pids:
                time.sleep(1.0)
        subprocess.run(['ip', 'netns', 'del', name], check=False)


class Hosts:
    """The lab and n robot namespaces with their sshds, in a temporary directory."""

    def __init__(self, n, tmp, one_host=False):
        self.n, self.tmp, self.one_host = n, tmp, one_host
        self.home = os.path.join(tmp, 'home')
        self.sshds = []
        # the hosts with an sshd: one per robot, or (one_host) the lab computer alone
        self.ids = [0] if one_host else list(range(n))

    def address(self, k):
        return LAB if self.one_host else NET + str(10 + k)

    def namespace(self, k):
        return PREFIX + 'lab' if self.one_host else robot_ns(k)

    def up(self):
        lab = PREFIX + 'lab'
        run('ip', 'netns', 'add', lab)
        run('ip', 'link', 'set', 'lo', 'up', ns=lab)
        run('ip', 'link', 'add', 'br0', 'type', 'bridge', ns=lab)
        run('ip', 'addr', 'add', LAB + '/24', 'dev', 'br0', ns=lab)
        run('ip', 'link', 'set', 'br0', 'up', ns=lab)
        for k in ([] if self.one_host else range(self.n)):
            ns = robot_ns(k)
            run('ip', 'netns', 'add', ns)
            run('ip', 'link', 'set', 'lo', 'up', ns=ns)
            # the veth pair: v<k> on the lab's bridge, eth0 in the robot's namespace
            run('ip', 'link', 'add', 'v%d' % k, 'type', 'veth', 'peer', 'name', 'eth0', 'netns', ns, ns=lab)
            run('ip', 'link', 'set', 'v%d' % k, 'master', 'br0', ns=lab)
            run('ip', 'link', 'set', 'v%d' % k, 'up', ns=lab)
            # no offloads: a frame is never larger than the MTU, so that hosts_check can put
            # link_emulator.py (a bad link in user space) on any robot's link
            run('ethtool', '-K', 'v%d' % k, *OFFLOADS, ns=lab, stdout=subprocess.DEVNULL)
            run('ethtool', '-K', 'eth0', *OFFLOADS, ns=ns, stdout=subprocess.DEVNULL)
            run('ip', 'addr', 'add', self.address(k) + '/24', 'dev', 'eth0', ns=ns)
            run('ip', 'link', 'set', 'eth0', 'up', ns=ns)
        self.keys()
        for k in self.ids:
            self.sshd(k)
        self.wait_sshd()

    def keys(self):
        ssh = os.path.join(self.home, '.ssh')
        os.makedirs(ssh, mode=0o700)
        run('ssh-keygen', '-q', '-t', 'ed25519', '-N', '', '-C', 'test-hosts', '-f', os.path.join(ssh, 'id_ed25519'))
        shutil.copy(os.path.join(ssh, 'id_ed25519.pub'), os.path.join(self.tmp, 'authorized_keys'))
        known = []
        for k in self.ids:
            key = os.path.join(self.tmp, 'host_key_%d' % k)
            run('ssh-keygen', '-q', '-t', 'ed25519', '-N', '', '-C', 'robot%d' % k, '-f', key)
            with open(key + '.pub') as f:
                known.append('%s %s' % (self.address(k), ' '.join(f.read().split()[:2])))
        with open(os.path.join(ssh, 'known_hosts'), 'w') as f:
            f.write('\n'.join(known) + '\n')

    def sshd(self, k):
        os.makedirs('/run/sshd', exist_ok=True)    # sshd's privilege separation directory
        cfg = os.path.join(self.tmp, 'sshd_config_%d' % k)
        with open(cfg, 'w') as f:
            f.write('\n'.join([
                'ListenAddress %s' % self.address(k), 'Port 22',
                'HostKey %s' % os.path.join(self.tmp, 'host_key_%d' % k),
                'PidFile %s' % os.path.join(self.tmp, 'sshd_%d.pid' % k),
                'AuthorizedKeysFile %s' % os.path.join(self.tmp, 'authorized_keys'),
                'PermitRootLogin prohibit-password', 'PasswordAuthentication no',
                'KbdInteractiveAuthentication no', 'UsePAM no', 'StrictModes no', 'PrintMotd no',
                'MaxStartups 50', 'LogLevel ERROR']) + '\n')
        log = open(os.path.join(self.tmp, 'sshd_%d.log' % k), 'w')
        # its own hostname (a UTS namespace): each robot is a host of its own in the messages
        self.sshds.append(subprocess.Popen(
            ['ip', 'netns', 'exec', self.namespace(k), 'unshare', '--uts', 'sh', '-c',
             'hostname %s && exec /usr/sbin/sshd -D -e -f %s' % ('lab' if self.one_host else 'robot%d' % k, cfg)],
            stdout=log, stderr=subprocess.STDOUT, start_new_session=True))

    def wait_sshd(self, timeout=20.0):
        deadline = time.monotonic() + timeout
        for k in self.ids:
            while True:
                out = run('ss', '-ltn', ns=self.namespace(k), capture_output=True, text=True).stdout
                if '%s:22' % self.address(k) in out:
                    break
                if time.monotonic() > deadline:
                    raise RuntimeError('robot%d: sshd not listening within %.0f s (%s)'
                                       % (k, timeout, os.path.join(self.tmp, 'sshd_%d.log' % k)))
                time.sleep(0.1)

    def hosts_file(self, agents, path, ros_ip=None):
        """The hosts file of machines.launch: agent k on robot k, as root, this workspace."""
        hosts = {}
        for k, a in enumerate(agents):
            hosts[a] = {'address': self.address(k)}
            if ros_ip and a in ros_ip:
                hosts[a]['ros_ip'] = ros_ip[a]
        with open(path, 'w') as f:
            yaml.safe_dump({'user': 'root', 'workspace': ROOT, 'hosts': hosts}, f)
        return path

    def down(self):
        for p in self.sshds:
            try:
                os.killpg(p.pid, signal.SIGTERM)
            except ProcessLookupError:
                pass
        for p in self.sshds:
            try:
                p.wait(5)
            except subprocess.TimeoutExpired:
                os.killpg(p.pid, signal.SIGKILL)
        remove_namespaces()


def keep_logs(lab_logs, out):
    """Copies a failed run's logs into ``out``: the lab's (its ROS_HOME) and, for each of its
    launches, the robots' (their roslaunch children log under the ssh user's ~/.ros/log/RUN_ID)."""
    shutil.rmtree(out, ignore_errors=True)
    shutil.copytree(lab_logs, os.path.join(out, 'lab'), symlinks=True, ignore_dangling_symlinks=True)
    for run_id in os.listdir(lab_logs):
        robots = os.path.join(os.path.expanduser('~root'), '.ros', 'log', run_id)
        if os.path.isdir(os.path.join(lab_logs, run_id)) and os.path.isdir(robots):
            shutil.copytree(robots, os.path.join(out, 'robots', run_id))
    print('test-hosts: the failed run\'s logs are in %s' % out, flush=True)
    print_tails(out)


def print_tails(out, lines=12):
    """The last lines of every log of a failed run, on stdout: a run inside a bare root
    (make test-fresh) loses its files with the root, and CI keeps only what was printed."""
    for folder, _, files in sorted(os.walk(out)):
        for name in sorted(files):
            path = os.path.join(folder, name)
            if not name.endswith('.log') or os.path.islink(path):
                continue
            try:
                with open(path, errors='replace') as f:
                    tail = f.readlines()[-lines:]
            except OSError:
                continue
            if tail:
                print('test-hosts: --- %s (last %d lines)' % (os.path.relpath(path, out), len(tail)))
                sys.stdout.write(''.join(tail) if tail[-1].endswith('\n') else ''.join(tail) + '\n')
    sys.stdout.flush()


def one_run(n, results, keep, one_host=False, seed=None, faults=None):
    """One rostest hosts.test: n robots on n hosts (one_host: every robot's nodes on the lab
    computer, over ssh all the same; no faults, for the comparison). faults: None is four
    robots on four hosts only. True if it passed."""
    faults = (n == 4 and not one_host) if faults is None else (faults and not one_host)
    tmp = tempfile.mkdtemp(prefix='test-hosts-%d.' % n)
    hosts = Hosts(n, tmp, one_host)
    try:
        hosts.up()
        config = os.path.join(ROOT, 'src', 'formation_bringup', 'config', CONFIGS[n])
        with open(config) as f:
            agents = yaml.safe_load(f)['agents']
        hosts_file = hosts.hosts_file(agents, os.path.join(tmp, 'hosts.yaml'))
        layout = {a: {'address': hosts.address(k), 'namespace': hosts.namespace(k),
                      'lab_link': 'lo' if one_host else 'v%d' % k} for k, a in enumerate(agents)}
        layout_file = os.path.join(tmp, 'layout.yaml')
        with open(layout_file, 'w') as f:
            yaml.safe_dump({'lab': LAB, 'robots': layout}, f)
        env = dict(os.environ, HOME=hosts.home, ROS_HOME=os.path.join(tmp, 'ros'), ROS_IP=LAB,
                   PATH='/usr/bin:/bin:/usr/sbin:/sbin:' + os.environ.get('PATH', ''), PYTHONDONTWRITEBYTECODE='1')
        env.pop('ROS_HOSTNAME', None)
        env.pop('ROS_MASTER_URI', None)
        seed = SEEDS[n] if seed is None else seed
        name = '%s%d' % ('one_host' if one_host else 'hosts', n)
        out = os.path.join(results, 'rostest-%s.xml' % name)
        cmd = ['bash', '-c', 'source %s/devel/setup.bash && exec rostest --results-filename=%s.xml formation_bringup '
               'hosts.test config:=%s hosts:=%s layout:=%s seed:=%d faults:=%s report:=%s'
               % (ROOT, name, config, hosts_file, layout_file, seed, 'true' if faults else 'false',
                  os.path.join(results, 'figures-%s.yaml' % name))]
        t0 = time.monotonic()
        p = run(*cmd, check=False, ns=PREFIX + 'lab', env=env)
        took = time.monotonic() - t0
        got = os.path.join(tmp, 'ros', 'test_results', 'formation_bringup', '%s.xml' % name)
        if os.path.exists(got):
            shutil.copy(got, out)
        print('test-hosts: %d robots on %s: %s in %.0f s' % (n, 'one host' if one_host else '%d hosts' % n,
                                                              'pass' if p.returncode == 0 else 'FAIL', took), flush=True)
        if p.returncode != 0:           # the logs, the lab's and (over ssh, under root's HOME) the robots'
            keep_logs(os.path.join(tmp, 'ros', 'log'), os.path.join(results, 'failed-%s' % name))
        return p.returncode == 0
    finally:
        hosts.down()
        if keep:
            print('test-hosts: kept %s' % tmp)
        else:
            shutil.rmtree(tmp, ignore_errors=True)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    ap.add_argument('--robots', default='4,8', help='comma-separated team sizes (4, 8)')
    ap.add_argument('--keep', action='store_true', help='keep the temporary directories (logs, keys)')
    ap.add_argument('--one-host', action='store_true', help='every robot\'s nodes on the lab computer (the comparison)')
    ap.add_argument('--seed', type=int, help='the spawn seed (default: 1 for four robots, 5 for eight)')
    ap.add_argument('--faults', choices=('auto', 'on', 'off'), default='auto',
                    help='the fault cases: auto (four robots on four hosts only), on, off')
    ap.add_argument('--results', default=os.path.join(ROOT, 'build', 'test_results', 'hosts'))
    a = ap.parse_args()
    if os.geteuid() != 0:
        sys.stderr.write('test-hosts: needs root (network namespaces, sshd); run it as root or with sudo\n')
        return 2
    sizes = [int(s) for s in a.robots.split(',') if s]
    bad = [s for s in sizes if s not in CONFIGS]
    if bad:
        sys.stderr.write('test-hosts: --robots %s: known sizes are %s\n' % (bad, sorted(CONFIGS)))
        return 2
    for tool in ('ip', 'ethtool', 'ssh-keygen', 'unshare', 'ss', '/usr/sbin/sshd'):
        if not shutil.which(tool):
            sys.stderr.write('test-hosts: %s is missing (tools/install-deps.sh installs it)\n' % tool)
            return 2
    os.makedirs(a.results, exist_ok=True)
    remove_namespaces()     # a run killed before its cleanup
    signal.signal(signal.SIGTERM, lambda *_: sys.exit(143))
    ok = True
    for n in sizes:
        ok = one_run(n, a.results, a.keep, a.one_host, a.seed, {'auto': None, 'on': True, 'off': False}[a.faults]) and ok
    return 0 if ok else 1


if __name__ == '__main__':
    sys.exit(main())
