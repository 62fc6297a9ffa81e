"""Running processes from tests, scripts and benchmarks so that none is left behind: a private
master on a free port, a clean stop of a whole launch, and waiting for it to be up.

Every test that starts a process goes through ``started`` (a context manager: the process, its
session and every descendant are stopped on every way out of the block, a failed assertion, a
timeout, Ctrl-C or rostest's SIGTERM included) or ``run`` (the same for a command waited for,
with a timeout); ``tools/test/unit/test_no_stray_processes.py`` fails on a test that calls
``subprocess`` itself. roslaunch starts every node in a session of its own, so neither the
launch's session nor its process group holds them: the tree of parent links does, found from
/proc while roslaunch lives.
"""
import contextlib
import os
import signal
import socket
import subprocess
import sys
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
    _terminate_is_exit()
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


def holding_master(uri):
    """The live processes (a set of (pid, start time)) whose environment says
    ``ROS_MASTER_URI=uri``: every node of a launch on a private master, even one whose launch has
    ended (an orphan belongs to init, no longer to the launch's tree). Processes of other users
    cannot be read and are not counted."""
    key = ('ROS_MASTER_URI=%s' % uri).encode()
    out = set()
    for pid, (_, start, state) in _process_table().items():
        if pid == os.getpid() or state == 'Z':
            continue
        try:
            with open('/proc/%d/environ' % pid, 'rb') as f:
                env = f.read().split(b'\0')
        except OSError:       # gone meanwhile, or not ours
            continue
        if key in env:
            out.add((pid, start))
    return out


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
    stop_tree(proc, timeout=timeout)


def stop_tree(proc, interrupt=True, timeout=20.0):
    """Stops ``proc`` (a Popen started in a session of its own) and every process it started:
    SIGINT to its process group (Ctrl-C in a terminal; ``interrupt`` False: straight to SIGKILL),
    ``timeout`` s for it to end, then SIGKILL to whatever of its session, group or descendants
    is left. Returns its exit code."""
    # the tree while it lives (once it has ended, its children belong to init, and its pid may
    # be another process's)
    procs = launch_processes(proc.pid) if proc.poll() is None else set()
    if proc.poll() is None and interrupt:
        try:
            os.killpg(proc.pid, signal.SIGINT)
            proc.wait(timeout=timeout)
        except (ProcessLookupError, subprocess.TimeoutExpired):
            pass
    procs |= launch_processes(proc.pid) if proc.poll() is None else set()
    try:
        os.killpg(proc.pid, signal.SIGKILL)
    except (ProcessLookupError, PermissionError):
        pass
    kill_all(procs)
    return proc.wait()


PR_SET_CHILD_SUBREAPER = 36   # linux/prctl.h


def become_subreaper():
    """Makes this process the parent of its orphaned descendants (Linux's child subreaper):
    a process whose parent ends is handed to this one instead of init, so that it can still be
    found (its children) and stopped. True if the kernel agreed."""
    import ctypes
    try:
        return ctypes.CDLL(None, use_errno=True).prctl(PR_SET_CHILD_SUBREAPER, 1, 0, 0, 0) == 0
    except (OSError, AttributeError):
        return False


def _children():
    """The pids of this process's live children."""
    me = os.getpid()
    return [p for p, (ppid, _, state) in _process_table().items() if ppid == me and state != 'Z']


def _reap():
    """Collects the exit status of every ended child (no zombie left behind)."""
    while True:
        try:
            pid, _ = os.waitpid(-1, os.WNOHANG)
        except ChildProcessError:
            return
        if pid == 0:
            return


def stop_orphans(timeout=3.0):
    """Stops every child of this process (a subreaper's orphans: the processes a child of
    it left running when it ended): SIGINT to each one's process group (as roslaunch stops a
    node), then SIGKILL to those left after ``timeout`` s, repeated for the orphans that
    their end hands on here. Returns how many it stopped."""
    deadline = time.monotonic() + timeout
    stopped = set()
    while True:
        _reap()
        kids = _children()
        if not kids:
            return len(stopped)
        late = time.monotonic() > deadline
        for pid in kids:
            if pid in stopped and not late:
                continue
            stopped.add(pid)
            for kill in ((lambda: os.killpg(pid, signal.SIGKILL)), (lambda: os.kill(pid, signal.SIGKILL))) if late \
                    else ((lambda: os.killpg(pid, signal.SIGINT)), (lambda: os.kill(pid, signal.SIGINT))):
                try:
                    kill()
                    break
                except (ProcessLookupError, PermissionError):
                    continue
        time.sleep(0.05)


def supervise(args, orphan_timeout=3.0, pass_fds=()):
    """Runs ``args`` as a child in a process group of its own and waits for it, as ``exec``
    would but staying its parent: SIGINT, SIGTERM and SIGHUP sent here are passed on to it
    (once: a terminal's Ctrl-C or roslaunch's signal to this process group does not reach it
    twice; it starts with their default actions, even where this process had SIGINT ignored),
    and when it ends, whatever it left running is stopped (stop_orphans; this process
    is made a subreaper first, so that those orphans come here, not to init). For a roslaunch
    started by a node: roslaunch stopped while it is still starting nodes can leave some of
    them running without a launch. ``pass_fds``: file descriptors the child inherits. Returns
    the child's exit code (128 + N for signal N)."""
    become_subreaper()
    # The handlers first: a signal that comes while the child starts is passed on once it has
    # started, and the child starts with each signal's default action (exec resets a handled
    # signal; an ignored one it would inherit: a roslaunch started from a script's background
    # job would have SIGINT ignored, and a shell there could not even trap it).
    started, early = [], []

    def forward(signum, frame):
        if not started:
            early.append(signum)
            return
        try:
            os.kill(started[0].pid, signum)
        except ProcessLookupError:
            pass
    for sig in (signal.SIGINT, signal.SIGTERM, signal.SIGHUP):
        signal.signal(sig, forward)
    proc = subprocess.Popen(list(args), process_group=0, pass_fds=pass_fds) if sys.version_info >= (3, 11) \
        else subprocess.Popen(list(args), preexec_fn=os.setpgrp, pass_fds=pass_fds)
    started.append(proc)
    for signum in early:
        forward(signum, None)
    code = proc.wait()
    stop_orphans(orphan_timeout)
    return 128 - code if code < 0 else code


def roslaunch_generated(xml, prefix):
    """Runs roslaunch on ``xml``, a launch file that exists only as long as roslaunch runs, under
    ``supervise`` (a node that ignores SIGINT is escalated in seconds, not roslaunch's default
    15 + 2 s: a user's Ctrl-C should stop everything promptly). Returns roslaunch's exit code.
    For launch_agents and launch_machines, which write the launch of a team they were given.

    The file (``prefix``-XXXX.launch in $ROS_LOG_DIR, else the temporary directory) is unlinked
    as soon as it is made, before it is written: roslaunch reads it through ``/dev/fd/N``, a
    descriptor of it that it inherits. So no file is left behind however this process ends,
    by SIGKILL too (roslaunch's escalation, a test's clean-up): the kernel frees it when the
    last descriptor closes."""
    import tempfile
    fd, path = tempfile.mkstemp(prefix=prefix + '-', suffix='.launch', dir=os.environ.get('ROS_LOG_DIR') or None)
    try:
        os.unlink(path)
        with os.fdopen(fd, 'w', closefd=False) as f:
            f.write(xml)
        return supervise(['roslaunch', '--disable-title', '--sigint-timeout', '4', '--sigterm-timeout', '2',
                          '/dev/fd/%d' % fd], pass_fds=(fd,))
    finally:
        os.close(fd)


def _terminate_is_exit():
    """rostest (and roslaunch) end a test past its time-limit with SIGINT, then SIGTERM: make
    SIGTERM unwind the stack too, so the ``finally`` of every ``started`` runs. Only in the
    main thread, and only where SIGTERM still has its default action."""
    import threading
    if threading.current_thread() is threading.main_thread() and \
            signal.getsignal(signal.SIGTERM) in (signal.SIG_DFL, None):
        def _exit(signum, frame):
            raise SystemExit(128 + signum)
        signal.signal(signal.SIGTERM, _exit)


@contextlib.contextmanager
def started(args, interrupt=True, stop_timeout=20.0, **popen):
    """``with started([...]) as proc:`` a Popen of ``args`` in a session of its own; on leaving
    the block, however it is left, ``stop_tree`` stops it and all it started (``interrupt``:
    SIGINT first, as a terminal's Ctrl-C, for a clean roslaunch shutdown)."""
    _terminate_is_exit()
    proc = subprocess.Popen(list(args), start_new_session=True, **popen)
    try:
        yield proc
    finally:
        stop_tree(proc, interrupt=interrupt, timeout=stop_timeout)


def run(args, timeout, check=False, **popen):
    """``subprocess.run`` for tests: waits up to ``timeout`` s for ``args`` (in a session of its
    own) and returns a CompletedProcess; on a timeout, or any exception, it and everything it
    started are killed first (then subprocess.TimeoutExpired is raised). ``check``,
    ``capture_output`` and ``text`` as subprocess.run's."""
    if popen.pop('capture_output', False):
        popen['stdout'], popen['stderr'] = subprocess.PIPE, subprocess.PIPE
    with started(args, interrupt=False, **popen) as proc:
        try:
            out, err = proc.communicate(timeout=timeout)
        except subprocess.TimeoutExpired:
            stop_tree(proc, interrupt=False)
            out, err = proc.communicate()
            raise subprocess.TimeoutExpired(args, timeout, output=out, stderr=err)
        if check and proc.returncode:
            raise subprocess.CalledProcessError(proc.returncode, args, out, err)
        return subprocess.CompletedProcess(args, proc.returncode, out, err)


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
