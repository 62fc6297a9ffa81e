"""robot_env.sh's check of a robot's address (formation_bringup.address_check): a wrong ROS_IP
fails with a message naming the robot and the address, before roslaunch waits for a child that
never answers (make test-hosts runs it across hosts)."""
import socket
import os

import pytest

from formation_bringup.address_check import check
from formation_common import processes

SCRIPT = os.path.join(os.path.dirname(os.path.abspath(__file__)), '..', '..', 'scripts', 'robot_env.sh')


@pytest.fixture
def master():
    """A listening socket on loopback: the master's port, as far as a TCP connect can tell."""
    s = socket.socket()
    s.bind(('127.0.0.1', 0))
    s.listen()
    yield 'http://127.0.0.1:%d/' % s.getsockname()[1]
    s.close()


def test_a_reachable_address_passes(master):
    assert check('turtle0', {'ROS_IP': '127.0.0.1', 'ROS_MASTER_URI': master}) is None


def test_an_address_of_another_host_is_named(master):
    why = check('turtle2', {'ROS_IP': '192.0.2.77', 'ROS_MASTER_URI': master})   # TEST-NET-1: nobody's
    assert 'robot turtle2' in why and 'ROS_IP=192.0.2.77 is not an address of this host' in why


def test_loopback_with_the_master_elsewhere_is_named():
    why = check('turtle1', {'ROS_IP': '127.0.0.1', 'ROS_MASTER_URI': 'http://192.0.2.1:11311'})
    assert 'robot turtle1' in why and 'ROS_IP=127.0.0.1 is loopback' in why


def test_an_unreachable_master_is_named():
    s = socket.socket()
    s.bind(('127.0.0.1', 0))
    port = s.getsockname()[1]
    s.close()                   # nobody listens there now
    why = check('turtle3', {'ROS_IP': '127.0.0.1', 'ROS_MASTER_URI': 'http://127.0.0.1:%d' % port})
    assert 'robot turtle3' in why and 'cannot be reached from ROS_IP=127.0.0.1' in why


@pytest.mark.parametrize('env, says', [
    ({'ROS_IP': '127.0.0.1'}, 'ROS_MASTER_URI is not set'),
    ({'ROS_IP': '127.0.0.1', 'ROS_MASTER_URI': 'lab:11311'}, 'is not http://HOST:PORT'),
    ({'ROS_MASTER_URI': 'http://127.0.0.1:1'}, 'neither ROS_IP nor ROS_HOSTNAME'),
    ({'ROS_HOSTNAME': 'no-such-host.invalid', 'ROS_MASTER_URI': 'http://127.0.0.1:1'}, 'does not resolve'),
])
def test_a_missing_setting_is_named(env, says):
    assert says in check('turtle0', env)


def test_the_env_loader_stops_before_the_command(master, tmp_path):
    """robot_env.sh with a wrong --ros-ip: exit 1 and the message, the command never runs."""
    marker = tmp_path / 'ran'
    env = dict(os.environ, ROS_MASTER_URI=master)
    p = processes.run(['bash', SCRIPT, '--robot', 'turtle2', '--ros-ip', '192.0.2.77', 'touch', str(marker)],
                       timeout=60, capture_output=True, text=True, env=env)
    assert p.returncode == 1 and not marker.exists()
    assert 'robot_env.sh: robot turtle2' in p.stderr and '192.0.2.77' in p.stderr
    p = processes.run(['bash', SCRIPT, '--robot', 'turtle2', '--ros-ip', '127.0.0.1', 'touch', str(marker)],
                       timeout=60, capture_output=True, text=True, env=env)
    assert p.returncode == 0 and marker.exists(), p.stderr
