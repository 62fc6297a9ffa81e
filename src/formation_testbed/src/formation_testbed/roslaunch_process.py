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


def _process_table():
    """{pid: (parent pid, start time in clock ticks, state)} of every process, from /proc."""
    table = {}
    for d in os.listdir('/proc'):
        if not d.isdigit():
            continue
        try:
            with open('/proc/%s/stat' % d) as f:
                stat = f.read()
        except OSError:       # gone meanwhile
            continue
        fields = stat[stat.rindex(')') + 2:].split()   # the command name may hold spaces
        table[int(d)] = (int(fields[1]), int(fields[19]), fields[0])
    return table


def launch_processes(pid):
    """The live processes of the launch whose roslaunch is ``pid``: roslaunch itself and its
    descendants (nodes, a nested roslaunch's nodes, the master), as a set of (pid, start time).

    roslaunch starts every node in a session of its own (setsid), so neither the launch's
    session nor its process group holds them: the parent links do, while roslaunch lives.
    The start time tells a process from a later one that reused its pid."""
    table = _process_table()
    children = {}
    for p, (ppid, _, _) in table.items():
        children.setdefault(ppid, []).append(p)
    out, todo = set(), [pid]
    while todo:
        p = todo.pop()
        if p in table and table[p][2] != 'Z':
            out.add((p, table[p][1]))
        todo.extend(children.get(p, ()))
    return out


def alive(processes):
    """Those of ``processes`` (from launch_processes) still running."""
    table = _process_table()
    return {(p, t) for p, t in processes if p in table and table[p][1] == t and table[p][2] != 'Z'}


def kill_all(processes):
    """SIGKILL to every one of ``processes`` still running."""
    for pid, _ in alive(processes):
        try:
            os.kill(pid, signal.SIGKILL)
        except ProcessLookupError:
            pass


def stop_roslaunch(proc, timeout=20.0):
    """Ctrl-C to the whole launch (as a terminal does), then SIGKILL whatever of it is left
    after ``timeout`` s, nodes included."""
    procs = launch_processes(proc.pid)
    if proc.poll() is None:
        os.killpg(proc.pid, signal.SIGINT)
        try:
            proc.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            procs |= launch_processes(proc.pid)
    kill_all(procs)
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
