"""Can this robot's nodes be reached? The env-loader's check (robot_env.sh), before roslaunch.

A robot whose ROS_IP (or ROS_HOSTNAME) is wrong registers with the master under an address the
others cannot reach: topics connect but no data flows, and roslaunch waits for a child that never
answers. This check fails at once instead, naming the robot and the address: the address must be
one of this host's, not loopback when the master is elsewhere, and the master must be reachable
from it. No ROS imports (it runs before the workspace's environment is trusted).

    python3 -m formation_bringup.address_check ROBOT     (reads ROS_IP, ROS_HOSTNAME, ROS_MASTER_URI)
"""
import errno
import ipaddress
import os
import socket
import subprocess
import sys
from urllib.parse import urlparse


def _is_loopback(address):
    try:
        return ipaddress.ip_address(address).is_loopback
    except ValueError:
        return False


def host_addresses():
    """This host's addresses (those of its network namespace), as `hostname -I` lists them."""
    try:
        return subprocess.run(['hostname', '-I'], capture_output=True, text=True, timeout=5).stdout.split()
    except (OSError, subprocess.SubprocessError):
        return []


def check(robot, env, timeout=3.0):
    """None if the robot's advertised address works, else the reason (naming robot and address)."""
    host = socket.gethostname()
    who = 'robot %s (host %s)' % (robot, host)
    master = env.get('ROS_MASTER_URI')
    if not master:
        return '%s: ROS_MASTER_URI is not set' % who
    url = urlparse(master)
    if not url.hostname or not url.port:
        return '%s: ROS_MASTER_URI=%s is not http://HOST:PORT' % (who, master)
    name, value = ('ROS_IP', env['ROS_IP']) if env.get('ROS_IP') else ('ROS_HOSTNAME', env.get('ROS_HOSTNAME'))
    if not value:
        return '%s: neither ROS_IP nor ROS_HOSTNAME is set: its nodes would advertise %s' % (who, host)
    try:
        address = socket.gethostbyname(value)
    except OSError as e:
        return '%s: %s=%s does not resolve here: %s' % (who, name, value, e)
    try:
        master_ip = socket.gethostbyname(url.hostname)
    except OSError as e:
        return '%s: the master\'s host %s (ROS_MASTER_URI=%s) does not resolve here: %s' % (who, url.hostname, master, e)
    if _is_loopback(address) and not _is_loopback(master_ip):
        return ('%s: %s=%s is loopback, but the master is at %s: the lab and the other robots could '
                'not reach this robot\'s nodes (its addresses: %s)' % (who, name, value, master, ' '.join(host_addresses())))
    s = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
    s.settimeout(timeout)
    try:
        try:
            s.bind((address, 0))
        except OSError as e:
            if e.errno == errno.EADDRNOTAVAIL:
                return ('%s: %s=%s is not an address of this host (its addresses: %s): the others could '
                        'not reach its nodes' % (who, name, value, ' '.join(host_addresses()) or 'none'))
            return '%s: cannot use %s=%s: %s' % (who, name, value, e)
        try:
            s.connect((master_ip, url.port))
        except OSError as e:
            return ('%s: the master at %s cannot be reached from %s=%s: %s (is the lab\'s ROS_IP one the '
                    'robots can reach?)' % (who, master, name, value, e.strerror or e))
    finally:
        s.close()
    return None


def main(argv=None):
    argv = sys.argv[1:] if argv is None else argv
    robot = argv[0] if argv else '?'
    reason = check(robot, os.environ)
    if reason:
        sys.stderr.write('robot_env.sh: %s\n' % reason)
        return 1
    return 0


if __name__ == '__main__':
    sys.exit(main())
