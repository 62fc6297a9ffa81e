"""No test starts a process it may leave behind: every process a test (a rostest checker, a unit
test) starts goes through formation_common.processes (``started``, ``run``),
which stops it, its session and all it started on every way out. This check reads every test
file's source (an AST walk) and fails on a direct subprocess / os process call."""
import ast
import os

from source_files import ROOT, python_files

# the calls that start a process without stopping it on every exit path
FORBIDDEN = {('subprocess', n) for n in ('Popen', 'run', 'call', 'check_call', 'check_output', 'getoutput',
                                         'getstatusoutput')} | \
            {('os', n) for n in ('system', 'popen', 'spawnl', 'spawnlp', 'spawnv', 'spawnvp', 'fork', 'execv',
                                 'execvp', 'posix_spawn', 'posix_spawnp')}


def files_under_test():
    """Every Python file in a test/ directory of the workspace (tools' own tests included)."""
    return [p for p in python_files() if os.sep + 'test' + os.sep in os.path.relpath(p, ROOT).join((os.sep, os.sep))]


def stray_calls(source, path='<source>'):
    """[(line, 'module.name')] of every forbidden call in ``source``: ``subprocess.Popen(...)``,
    ``from subprocess import Popen`` then ``Popen(...)``, ``os.system(...)``."""
    tree = ast.parse(source, path)
    aliases = {}                                  # local name -> (module, name)
    modules = {}                                  # local name -> module
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and node.module in ('subprocess', 'os'):
            for a in node.names:
                aliases[a.asname or a.name] = (node.module, a.name)
        elif isinstance(node, ast.Import):
            for a in node.names:
                if a.name in ('subprocess', 'os'):
                    modules[a.asname or a.name] = a.name
    out = []
    for node in ast.walk(tree):
        if not isinstance(node, ast.Call):
            continue
        f = node.func
        if isinstance(f, ast.Attribute) and isinstance(f.value, ast.Name) and f.value.id in modules:
            key = (modules[f.value.id], f.attr)
        elif isinstance(f, ast.Name) and f.id in aliases:
            key = aliases[f.id]
        else:
            continue
        if key in FORBIDDEN:
            out.append((node.lineno, '.'.join(key)))
    return out


def test_no_test_starts_a_process_by_itself():
    files = files_under_test()
    assert len(files) > 50, 'found only %d test files: is ROOT right?' % len(files)
    bad = []
    for path in files:
        with open(path) as f:
            for line, call in stray_calls(f.read(), path):
                bad.append('%s:%d: %s' % (os.path.relpath(path, ROOT), line, call))
    assert bad == [], ('these tests start processes themselves; use formation_common.processes '
                       '(started / run), which stops them on every way out:\n' + '\n'.join(bad))


def test_the_check_sees_each_way_of_calling():
    src = ('import subprocess\nimport subprocess as sp\nfrom subprocess import Popen\nimport os\n'
           'subprocess.run(["x"])\nsp.check_output(["x"])\nPopen(["x"])\nos.system("x")\n'
           'subprocess.TimeoutExpired\nos.kill(1, 0)\n')
    assert stray_calls(src) == [(5, 'subprocess.run'), (6, 'subprocess.check_output'), (7, 'subprocess.Popen'),
                                (8, 'os.system')]
