"""formation_common.processes: a process started by a test is stopped with everything it started
(a grandchild in a session of its own, as roslaunch starts its nodes) however the block ends."""
import subprocess
import time

import pytest

from formation_common import processes


def _alive(pid):
    try:
        with open('/proc/%d/stat' % pid) as f:
            return f.read().rsplit(')', 1)[1].split()[0] != 'Z'
    except OSError:
        return False


def _gone(pid, within=5.0):
    deadline = time.monotonic() + within
    while _alive(pid) and time.monotonic() < deadline:
        time.sleep(0.02)
    return not _alive(pid)


# a shell that starts a sleeper in a new session (setsid), prints its pid and waits
PARENT = ['/bin/sh', '-c', 'setsid sleep 300 & echo $!; wait']


def test_started_stops_a_grandchild_in_its_own_session_when_the_block_fails(tmp_path):
    with pytest.raises(AssertionError):
        with processes.started(PARENT, stdout=subprocess.PIPE, text=True) as proc:
            grandchild = int(proc.stdout.readline())
            assert _alive(grandchild)
            assert False, 'a failing check'
    assert proc.returncode is not None
    assert _gone(grandchild), 'the grandchild outlived the block'


def test_run_kills_the_tree_on_a_timeout():
    with pytest.raises(subprocess.TimeoutExpired) as e:
        processes.run(['/bin/sh', '-c', 'setsid sleep 300 & echo $!; wait'], timeout=1.0,
                      capture_output=True, text=True)
    assert _gone(int(e.value.output.split()[0]))


def test_run_returns_the_output_and_checks():
    r = processes.run(['/bin/sh', '-c', 'echo out; echo err >&2; exit 3'], timeout=30.0, capture_output=True,
                      text=True)
    assert (r.returncode, r.stdout, r.stderr) == (3, 'out\n', 'err\n')
    with pytest.raises(subprocess.CalledProcessError):
        processes.run(['/bin/false'], timeout=30.0, check=True)


def test_an_ended_process_is_not_looked_up_again(monkeypatch):
    # its pid may belong to another process by then: only its own group is signalled
    with processes.started(['/bin/true']) as proc:
        proc.wait()
        monkeypatch.setattr(processes, 'launch_processes', lambda pid: pytest.fail('looked up pid %d' % pid))
    assert proc.returncode == 0


# supervise() changes the calling process (subreaper, signal handlers): each test runs it in a
# Python of its own. The supervised shell starts a sleeper in a session of its own, as roslaunch
# starts a node, prints the sleeper's pid and exits (or waits) without stopping it.
SUPERVISOR = ('import sys; from formation_common.processes import supervise; '
              'sys.exit(supervise(["/bin/sh", "-c", sys.argv[1]]))')


def _ignore_sigint():
    import signal
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def _supervisor(shell):
    import os
    import sys
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(sys.path))
    # started with SIGINT ignored, as a command started in the background of a script is (CI's
    # case): ignored on entry, a shell cannot trap it, and the child would inherit that
    return processes.started([sys.executable, '-c', SUPERVISOR, shell], stdout=subprocess.PIPE, text=True, env=env,
                             preexec_fn=_ignore_sigint)


def test_supervise_stops_what_its_child_left_running_and_returns_its_code():
    # the orphan: without a subreaper it would go to init and run on
    with _supervisor('setsid sleep 60 & echo $!; exit 3') as proc:
        orphan = int(proc.stdout.readline())
        try:
            assert proc.wait(timeout=20.0) == 3
            assert not _alive(orphan), 'the supervisor ended while its child\'s orphan still ran'
        finally:
            processes.kill_all({(orphan, processes._process_table().get(orphan, (0, 0))[1])})


def test_supervise_passes_a_ctrl_c_on_to_a_child_out_of_its_process_group():
    import os
    import signal
    # a child that waits for a SIGINT, then exits 5; out of the supervisor's process group, so
    # that a signal to the group (a terminal's Ctrl-C, roslaunch stopping a node) reaches it once
    shell = 'n=0; trap "n=1" INT; setsid sleep 60 & echo $! $$; ' \
            'while [ $n -eq 0 ]; do sleep 0.05; done; exit 5'
    with _supervisor(shell) as proc:
        orphan, child = map(int, proc.stdout.readline().split())
        assert os.getpgid(child) != os.getpgid(proc.pid)
        os.killpg(proc.pid, signal.SIGINT)   # as roslaunch stops a node: its whole process group
        assert proc.wait(timeout=20.0) == 5
        assert _gone(orphan, within=1.0)


GENERATED = ('import sys; from formation_common.processes import roslaunch_generated; '
             'sys.exit(roslaunch_generated(sys.argv[1], "agents"))')


def _fake_roslaunch(tmp_path, body):
    """A ``roslaunch`` first on PATH: a shell that prints the path of its launch file (its last
    argument) and the file's first line, then runs ``body``."""
    import os
    fake = tmp_path / 'bin' / 'roslaunch'
    fake.parent.mkdir()
    fake.write_text('#!/bin/sh\nfor f; do :; done\necho "$f"; echo "$(head -n 1 "$f")"\n' + body + '\n')
    fake.chmod(0o755)
    return dict(os.environ, PATH='%s:%s' % (fake.parent, os.environ['PATH']), ROS_LOG_DIR=str(tmp_path))


def _generated(env, xml):
    import os
    import sys
    env = dict(env, PYTHONPATH=os.pathsep.join(sys.path))
    return processes.started([sys.executable, '-c', GENERATED, xml], stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                             text=True, env=env, preexec_fn=_ignore_sigint)


def _left(tmp_path):
    """Launch files left in the generated file's directory ($ROS_LOG_DIR)."""
    return sorted(p.name for p in tmp_path.iterdir() if p.name.endswith('.launch'))


def test_a_generated_launch_file_is_read_by_roslaunch_and_never_left_on_disk(tmp_path):
    env = _fake_roslaunch(tmp_path, 'echo up; read x; exit 4')
    with _generated(env, '<launch><!-- team --></launch>') as proc:
        path = proc.stdout.readline().strip()
        assert proc.stdout.readline().strip() == '<launch><!-- team --></launch>'
        assert proc.stdout.readline().strip() == 'up'
        assert path.startswith('/dev/fd/'), path
        assert _left(tmp_path) == [], 'the generated launch file is on disk while roslaunch runs'
        proc.stdin.close()
        assert proc.wait(timeout=20.0) == 4, 'roslaunch\'s exit code is not passed on'
    assert _left(tmp_path) == []


def test_a_generated_launch_file_is_not_left_after_a_ctrl_c_or_a_sigkill(tmp_path):
    import os
    import signal
    env = _fake_roslaunch(tmp_path, 'n=0; trap "n=1" INT; echo up $$; while [ $n -eq 0 ]; do sleep 0.05; done; exit 2')
    with _generated(env, '<launch/>') as proc:
        proc.stdout.readline()
        assert proc.stdout.readline().strip() == '<launch/>'
        assert proc.stdout.readline().startswith('up ')
        os.killpg(proc.pid, signal.SIGINT)
        assert proc.wait(timeout=20.0) == 2
    assert _left(tmp_path) == []
    with _generated(env, '<launch/>') as proc:
        proc.stdout.readline()
        proc.stdout.readline()
        up, pid = proc.stdout.readline().split()
        assert up == 'up'
        try:
            proc.kill()   # the supervisor itself, as roslaunch's escalation or a test's clean-up can
            proc.wait(timeout=20.0)
            assert _left(tmp_path) == [], 'a SIGKILL left the generated launch file behind'
        finally:
            # the fake roslaunch, orphaned by the SIGKILL (no supervisor is left to stop it)
            try:
                os.kill(int(pid), signal.SIGKILL)
            except ProcessLookupError:
                pass
