"""The package graph keeps the layout of ARCHITECTURE.md ("Packages"): packages by where they run.

Every catkin package of the workspace has a role. A package may depend only on the roles its own
role allows (ALLOWED): nothing a robot runs (the robot side, the safety layer, the shared
utilities, the messages) and not the formation law either depends on the simulator, the testbed
or the bringup. The edges are read from three places, and each must be declared in package.xml:

- Python imports (any depth, in .py files and the nodes' scripts) of another workspace package's
  module (``formation_safety.central``, ``formation_msgs.msg``);
- launch and test files (``pkg="X"``, ``$(find X)``);
- package.xml itself (build, exec, build_export and test dependencies).

Code under ``test/`` may also use TEST_ALLOWED (the simulator's kinematics in a unit test), and its
edges may be test_depends. The graph of declared dependencies has no cycle: catkin orders
packages by their build and test dependencies and the run dependencies of those, and refuses a
cycle; ENTRY_EDGES lists the one run-time edge that points up (the design's entry point,
``roslaunch formation_stabilization square.launch``, brings up formation_bringup's system).
"""
import os
import re
import xml.etree.ElementTree as ET

import pytest

from source_files import ROOT, SKIP_DIRS, imports, is_python


ROLE = {
    'formation_msgs': 'messages', 'turtlesim': 'messages',
    'formation_common': 'common',
    'pose_conv': 'robot', 'first_turn_then_move': 'robot',
    'formation_safety': 'safety',
    'formation_stabilization': 'formation',
    'headless_turtlesim': 'simulator',
    'formation_testbed': 'testbed',
    'formation_bringup': 'bringup',
    'rosbag_tests': 'tests', 'turtlesim_cpp_client': 'tests',
}
# role -> the roles it may depend on (its own included)
ALLOWED = {
    'messages': {'messages'},
    'common': {'common', 'messages'},
    'robot': {'robot', 'common', 'messages'},
    'safety': {'safety', 'common', 'messages'},
    'formation': {'formation', 'common', 'messages'},
    'simulator': {'simulator', 'messages'},
    'testbed': {'testbed', 'formation', 'safety', 'robot', 'simulator', 'common', 'messages'},
    'bringup': {'bringup', 'testbed', 'formation', 'safety', 'robot', 'simulator', 'common', 'messages'},
    'tests': set(ROLE.values()),
}
# what a package's tests may use besides: turtlesim's kinematics and world, the simulator to drive;
# the simulator's tests, formation_common.processes (a launch stopped on every way out)
TEST_ALLOWED = {'robot': {'simulator'}, 'safety': {'simulator'}, 'formation': {'simulator'},
                'simulator': {'common'}}
# (from, to): run-time edges allowed against the layering, each for a reason given in package.xml
ENTRY_EDGES = {('formation_stabilization', 'formation_bringup')}

RUN_TAGS = ('depend', 'build_depend', 'exec_depend', 'build_export_depend', 'run_depend', 'buildtool_depend')
LAUNCH_REF = re.compile(r'pkg="([A-Za-z0-9_]+)"|\$\(find ([A-Za-z0-9_]+)\)')


def packages():
    """{name: (dir, {'run': set, 'test': set})} of every workspace package (declared deps)."""
    out = {}
    for d, dirs, files in os.walk(ROOT):
        dirs[:] = sorted(x for x in dirs if x not in SKIP_DIRS)
        if 'package.xml' in files:
            root = ET.parse(os.path.join(d, 'package.xml')).getroot()
            deps = {'run': set(), 'test': set()}
            for el in root:
                if el.tag in RUN_TAGS:
                    deps['run'].add(el.text.strip())
                elif el.tag == 'test_depend':
                    deps['test'].add(el.text.strip())
            out[root.findtext('name').strip()] = (d, deps)
    return out


def used_edges(pkgs, pkg_dir=None):
    """[(from package, to package, file, is_test)] of every use of one workspace package by another,
    found in the files under each package's directory (or under ``pkg_dir`` for one package)."""
    dirs = {name: d for name, (d, _) in pkgs.items()}
    # nested packages (headless_turtlesim/turtlesim): a file belongs to its innermost package
    owner_of = sorted(dirs.items(), key=lambda kv: -len(kv[1]))
    edges = []
    for name, d in dirs.items():
        for sub, subdirs, files in os.walk(d):
            subdirs[:] = sorted(x for x in subdirs if x not in SKIP_DIRS)
            for f in sorted(files):
                path = os.path.join(sub, f)
                owner = next(n for n, od in owner_of if path.startswith(od + os.sep))
                if owner != name:
                    continue
                is_test = (os.sep + 'test' + os.sep) in path[len(d):] + os.sep
                used = set()
                if is_python(path):
                    used = imports(path)
                elif f.endswith(('.launch', '.test', '.xml')) and f != 'package.xml':
                    with open(path) as fh:
                        used = {a or b for a, b in LAUNCH_REF.findall(fh.read())}
                for other in sorted(used & set(pkgs) - {name}):
                    edges.append((name, other, os.path.relpath(path, ROOT), is_test))
    return edges


def forbidden(pkgs, edges):
    """Problems: a use the layering forbids, or a use not declared in package.xml."""
    problems = []
    for a, b, path, is_test in edges:
        ra, rb = ROLE[a], ROLE[b]
        ok_roles = ALLOWED[ra] | (TEST_ALLOWED.get(ra, set()) if is_test else set())
        if rb not in ok_roles and (a, b) not in ENTRY_EDGES:
            problems.append('%s (%s, %s) uses %s (%s): a %s package may use only %s'
                            % (path, a, ra, b, rb, ra, ', '.join(sorted(ok_roles))))
        declared = pkgs[a][1]['run'] | (pkgs[a][1]['test'] if is_test else set())
        if b not in declared:
            problems.append('%s uses %s: %s/package.xml needs <%s>%s</%s>'
                            % (path, b, a, 'test_depend' if is_test else 'exec_depend', b,
                               'test_depend' if is_test else 'exec_depend'))
    for a, (_, deps) in sorted(pkgs.items()):
        for kind in ('run', 'test'):
            for b in sorted(deps[kind] & set(pkgs)):
                ok_roles = ALLOWED[ROLE[a]] | (TEST_ALLOWED.get(ROLE[a], set()) if kind == 'test' else set())
                if ROLE[b] not in ok_roles and (a, b) not in ENTRY_EDGES:
                    problems.append('%s/package.xml declares %s (%s): a %s package may depend only on %s'
                                    % (a, b, ROLE[b], ROLE[a], ', '.join(sorted(ok_roles))))
    return problems


def cycles(pkgs):
    """Cycles of the declared graph (run and test dependencies), the ENTRY_EDGES left out."""
    graph = {a: {b for b in (deps['run'] | deps['test']) & set(pkgs) if (a, b) not in ENTRY_EDGES}
             for a, (_, deps) in pkgs.items()}
    found, state, stack = [], {}, []

    def visit(a):
        state[a] = 'open'
        stack.append(a)
        for b in sorted(graph[a]):
            if state.get(b) == 'open':
                found.append(stack[stack.index(b):] + [b])
            elif b not in state:
                visit(b)
        stack.pop()
        state[a] = 'done'
    for a in sorted(graph):
        if a not in state:
            visit(a)
    return found


@pytest.fixture(scope='module')
def pkgs():
    return packages()


def test_every_package_has_a_role(pkgs):
    assert sorted(pkgs) == sorted(ROLE), 'ROLE (and ARCHITECTURE.md) must name every package'


def test_no_package_uses_what_its_role_forbids_and_every_use_is_declared(pkgs):
    problems = forbidden(pkgs, used_edges(pkgs))
    assert not problems, '\n'.join(problems)


def test_the_declared_graph_has_no_cycle(pkgs):
    assert cycles(pkgs) == []


def test_nothing_a_robot_runs_imports_the_simulator_or_the_testbed(pkgs):
    # the same rule, said for the modules a robot runs: no non-test file of the robot side, the
    # safety layer or the shared utilities names the simulator's or the testbed's modules
    bad = [(path, b) for a, b, path, is_test in used_edges(pkgs)
           if ROLE[a] in ('robot', 'safety', 'common', 'messages') and not is_test
           and ROLE[b] in ('simulator', 'testbed', 'bringup')]
    assert bad == []


def test_the_checks_catch_a_forbidden_edge_a_cycle_and_an_undeclared_use(pkgs):
    # the checks themselves, on edges put in on purpose
    safety_dir = pkgs['formation_safety'][0]
    fake = [('formation_safety', 'headless_turtlesim', os.path.join(safety_dir, 'x.py'), False)]
    assert any('a safety package may use only' in p for p in forbidden(pkgs, fake))
    assert any('needs <exec_depend>headless_turtlesim' in p for p in forbidden(pkgs, fake))
    looped = {k: (d, {'run': set(v['run']), 'test': set(v['test'])}) for k, (d, v) in pkgs.items()}
    looped['formation_common'][1]['run'].add('formation_safety')
    assert cycles(looped)
