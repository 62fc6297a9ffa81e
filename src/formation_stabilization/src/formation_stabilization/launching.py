"""Helpers of the launch files, ROS-free: seeded spawn positions and the per-agent launch file.

roslaunch XML cannot loop over a list, so the nodes of each configured agent are started from a
launch file generated at launch time from the configuration's ``agents``.
"""
from xml.sax.saxutils import quoteattr

import numpy as np

WORLD = 11.088889  # turtlesim's world: 500 px at 45 px/m (float32 of 499/45)


def spawn_poses(n, seed, world=WORLD, margin=1.0, min_separation=1.0, tries=10000):
    """n poses (x, y, theta) uniform in [margin, world - margin]^2 with random headings, at least
    ``min_separation`` apart where that is possible; the same seed gives the same poses."""
    rng = np.random.default_rng(seed)
    poses = []
    for _ in range(n):
        for attempt in range(tries):
            x, y = rng.uniform(margin, world - margin, 2)
            if all(np.hypot(x - px, y - py) >= min_separation for px, py, _ in poses):
                break
        poses.append((float(x), float(y), float(rng.uniform(-np.pi, np.pi))))
    return poses


def agents_launch_xml(agents, agent_launch, args=()):
    """A launch file that includes ``agent_launch`` once per agent with ``agent:=<name>`` and the
    given extra (name, value) args."""
    lines = ['<launch>']
    for name in agents:
        lines.append('  <include file=%s>' % quoteattr(agent_launch))
        lines.append('    <arg name="agent" value=%s/>' % quoteattr(name))
        for k, v in args:
            lines.append('    <arg name=%s value=%s/>' % (quoteattr(k), quoteattr(str(v))))
        lines.append('  </include>')
    lines.append('</launch>')
    return '\n'.join(lines) + '\n'


def free_port():
    """A TCP port free on the loopback interface now (for a private ROS master)."""
    import socket
    s = socket.socket()
    s.bind(('127.0.0.1', 0))
    port = s.getsockname()[1]
    s.close()
    return port


def start_roslaunch(args, quiet=False):
    """Starts ``roslaunch ARGS`` on a private master (a free port; roslaunch starts the master)
    in a session of its own; returns the Popen. Sets ROS_MASTER_URI in this process too, so
    that a rospy client here talks to that master."""
    import os
    import subprocess
    os.environ['ROS_MASTER_URI'] = 'http://127.0.0.1:%d' % free_port()
    out = subprocess.DEVNULL if quiet else None
    return subprocess.Popen(['roslaunch', '--disable-title'] + list(args), start_new_session=True,
                            stdout=out, stderr=out)


def session_pids(sid):
    """Processes still alive in session ``sid`` (a launch started by start_roslaunch: roslaunch
    gives every node a process group of its own, the session holds them all)."""
    import subprocess
    out = subprocess.run(['pgrep', '-s', str(sid)], capture_output=True, text=True).stdout
    return [int(p) for p in out.split()]


def stop_roslaunch(proc, timeout=20.0):
    """Ctrl-C to the whole launch (as a terminal does), then SIGKILL whatever of its session is left."""
    import os
    import signal
    import subprocess
    if proc.poll() is None:
        os.killpg(proc.pid, signal.SIGINT)
        try:
            proc.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            pass
    for pid in session_pids(proc.pid):
        try:
            os.kill(pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
    proc.wait()


def wait_for_launch(proc, param='/use_sim_time', timeout=60.0):
    """Waits until the launch's master is up with its parameters loaded (``param`` set), so that
    a rospy client initialised afterwards picks up /use_sim_time. False on timeout or exit."""
    import time
    import rosgraph
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline and proc.poll() is None:
        try:
            if rosgraph.Master('/wait_for_launch').hasParam(param):
                return True
        except Exception:  # master not up yet
            pass
        time.sleep(0.1)
    return False
