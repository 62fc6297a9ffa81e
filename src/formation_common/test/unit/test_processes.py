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
