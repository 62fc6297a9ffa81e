"""Running roslaunch from scripts, benchmarks and tests: a private master on a free port, a
clean stop of the whole launch, and waiting for it to be up."""
import os
import signal
import socket
import subprocess
import time


def free_port():
    """A TCP port free on the loopback interface now (for a private ROS master)."""
    s = socket.socket()
    s.bind(('127.0.0.1', 0))
    port = s.getsockname()[1]
    s.close()
    return port


def start_roslaunch(args, quiet=False):
    """Starts ``roslaunch ARGS`` on a private master (a free port; roslaunch starts the master)
    in a session of its own; returns the Popen. Sets ROS_MASTER_URI in this process too, so
    that a rospy client here talks to that master."""
    os.environ['ROS_MASTER_URI'] = 'http://127.0.0.1:%d' % free_port()
    out = subprocess.DEVNULL if quiet else None
    return subprocess.Popen(['roslaunch', '--disable-title'] + list(args), start_new_session=True,
                            stdout=out, stderr=out)


def session_pids(sid):
    """Processes still alive in session ``sid`` (a launch started by start_roslaunch: roslaunch
    gives every node a process group of its own, the session holds them all)."""
    out = subprocess.run(['pgrep', '-s', str(sid)], capture_output=True, text=True).stdout
    return [int(p) for p in out.split()]


def stop_roslaunch(proc, timeout=20.0):
    """Ctrl-C to the whole launch (as a terminal does), then SIGKILL whatever of its session is left."""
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
