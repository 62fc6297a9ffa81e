"""tools/mutate.py (make mutate): its list of mutants is up to date with the source, and a
mutated file is always written back: after the tests, on an error, on SIGTERM."""
import ast
import os
import signal
import subprocess
import sys
import time
import xml.etree.ElementTree as ET

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))))
sys.path.insert(0, os.path.join(ROOT, 'tools'))
import mutate  # noqa: E402
from formation_common.processes import started  # noqa: E402


@pytest.mark.parametrize('m', mutate.MUTANTS, ids=[m['name'] for m in mutate.MUTANTS])
def test_every_mutant_applies_once_and_still_parses(m):
    assert mutate.occurrences(m) == 1, 'the list is out of date: %s' % m['file']
    with open(os.path.join(ROOT, m['file'])) as f:
        text = f.read()
    assert m['new'] != m['old']
    mutated = text.replace(m['old'], m['new'])
    if m['file'].endswith(('.launch', '.test', '.xml')):
        ET.fromstring(mutated)                       # a launch file that roslaunch can still read
    else:
        ast.parse(mutated)     # a syntax error would be "killed" by anything


def test_mutants_are_named_once_with_tests_that_exist():
    names = [m['name'] for m in mutate.MUTANTS]
    assert len(names) == len(set(names)) and len(names) >= 15
    for m in mutate.MUTANTS:
        assert m['tests'], m['name']
        for t in m['tests']:
            if t.startswith('rostest:'):
                pkg, test = t[len('rostest:'):].split()[:2]
                found = [d for d, _, files in os.walk(os.path.join(ROOT, 'src')) if test in files]
                found += [d for d, _, files in os.walk(os.path.join(ROOT, 'rosbag_tests')) if test in files]
                assert found, t
            else:
                assert os.path.isfile(os.path.join(ROOT, t.split('::')[0])), t


def test_the_documentation_lists_every_mutant():
    with open(os.path.join(ROOT, 'doc', 'testing.md')) as f:
        doc = f.read()
    assert [m['name'] for m in mutate.MUTANTS if '`%s`' % m['name'] not in doc] == []


def test_apply_restores_and_refuses_what_is_not_there_once(tmp_path):
    f = tmp_path / 'mod.py'
    f.write_text('x = 1\ny = 2\n')
    with mutate.apply(str(f), 'y = 2', 'y = 3'):
        assert f.read_text() == 'x = 1\ny = 3\n'
    assert f.read_text() == 'x = 1\ny = 2\n'
    with pytest.raises(RuntimeError):
        with mutate.apply(str(f), 'x = 1', 'x = 0'):
            raise RuntimeError('a crash in the middle')
    assert f.read_text() == 'x = 1\ny = 2\n'
    f.write_text('a\na\n')
    for old in ('a', 'b'):
        with pytest.raises(ValueError):
            mutate.apply(str(f), old, 'c')
        assert f.read_text() == 'a\na\n'


def _package(tmp_path, monkeypatch, test_body):
    """A module and its test in a temporary 'workspace' that mutate.py takes as its root."""
    (tmp_path / 'mod.py').write_text('def double(x):\n    return 2 * x\n')
    (tmp_path / 'test_mod.py').write_text('import mod\n\n\ndef test_double():\n' + test_body)
    monkeypatch.setattr(mutate, 'ROOT', str(tmp_path))
    return str(tmp_path / 'mutate.log')


def test_killed_survived_and_broken(tmp_path, monkeypatch):
    log = _package(tmp_path, monkeypatch, '    assert mod.double(2) == 4\n')
    caught = mutate.mutant('wrong', 'mod.py', '2 * x', '3 * x', ['test_mod.py'], '')
    equivalent = mutate.mutant('same', 'mod.py', '2 * x', 'x + x', ['test_mod.py'], '')
    stale = mutate.mutant('gone', 'mod.py', '4 * x', '3 * x', ['test_mod.py'], '')
    rows = mutate.run_mutants([caught, equivalent, stale], log)
    assert [r[1] for r in rows] == ['KILLED', 'SURVIVED', 'BROKEN']
    assert rows[0][3] == ['test_mod.py::test_double'] and rows[1][3] == rows[2][3] == []
    assert (tmp_path / 'mod.py').read_text() == 'def double(x):\n    return 2 * x\n'


def test_sigterm_writes_the_file_back_and_stops_the_tests(tmp_path, monkeypatch):
    pid_file = tmp_path / 'pid'
    log = _package(tmp_path, monkeypatch, '    import os, time\n    open(%r, "w").write(str(os.getpid()))\n'
                   '    time.sleep(60)\n' % str(pid_file))
    original = (tmp_path / 'mod.py').read_text()
    script = ('import sys; sys.path.insert(0, %r); import mutate; mutate.ROOT = %r; mutate.install_handlers(); '
              "mutate.run_mutants([mutate.mutant('m', 'mod.py', '2 * x', '3 * x', ['test_mod.py'], '')], %r)"
              % (os.path.join(ROOT, 'tools'), str(tmp_path), log))
    # checked inside the block: started's own clean-up on the way out must not do mutate's job
    with started([sys.executable, '-c', script], interrupt=False, stdout=subprocess.DEVNULL,
                 stderr=subprocess.DEVNULL) as proc:
        deadline = time.monotonic() + 30
        while (tmp_path / 'mod.py').read_text() == original:
            assert time.monotonic() < deadline and proc.poll() is None, 'the file was never mutated'
            time.sleep(0.05)
        while not pid_file.exists() or not pid_file.read_text():     # its test running
            assert time.monotonic() < deadline and proc.poll() is None, 'the test never ran'
            time.sleep(0.05)
        proc.send_signal(signal.SIGTERM)
        assert proc.wait(timeout=20) != 0
        assert (tmp_path / 'mod.py').read_text() == original
        with pytest.raises(ProcessLookupError):          # the tests' process was killed and reaped
            os.kill(int(pid_file.read_text()), 0)
