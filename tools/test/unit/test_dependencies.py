"""Every third-party thing the workspace uses is declared and installed.

For each module imported anywhere in the repository (``import x`` / ``from x import ...``, at
any depth of the file, in .py files and in the nodes' extension-less scripts):

- it is declared in the ``package.xml`` of the package whose file imports it, under the ROS
  name for ROS packages (``rospy``, ``genpy``) and the Debian name otherwise (``python3-yaml``):
  ``exec_depend``/``depend`` for node and library code, ``test_depend`` also counts for code
  under ``test/``; code outside every package (``bench/``, ``tools/``) needs a declaration in
  some package;
- the Debian package that ships it (``dpkg -S``) is in ``tools/install-deps.sh --list``, or is
  a direct dependency (Depends/Pre-Depends) of a package in that list.

The commands the Makefile and the tests run (compilers included: catkin's CMake project needs
C and C++) are checked the same way. The checks ask dpkg about this machine, so they run after
``tools/install-deps.sh`` (as ``make test`` does).
"""
import functools
import importlib.util
import os
import re
import shutil
import sys
import xml.etree.ElementTree as ET

import pytest

from formation_common.processes import run
from source_files import ROOT, SKIP_DIRS, imports, python_files


# Commands run by the Makefile, the tools and the tests (not through a Python import).
COMMANDS = ['cc', 'g++', 'cmake', 'catkin_make', 'catkin_lint', 'catkin_test_results',
            'rosrun', 'roslaunch', 'rostest', 'rosbag', 'roscore', 'rosparam', 'rosnode']
# Modules run with ``python3 -m`` by the Makefile.
RUN_MODULES = ['pytest', 'pyflakes']


def packages():
    """{catkin package dir: (name, {dependency kind: set of keys})} of the workspace."""
    out = {}
    for d, dirs, files in os.walk(ROOT):
        dirs[:] = [x for x in dirs if x not in SKIP_DIRS]
        if 'package.xml' in files:
            root = ET.parse(os.path.join(d, 'package.xml')).getroot()
            deps = {}
            for el in root:
                if el.tag.endswith('depend'):
                    deps.setdefault(el.tag, set()).add(el.text.strip())
            out[d] = (root.findtext('name').strip(), deps)
    return out


def local_modules(pkgs):
    """Names that resolve inside the workspace: its catkin packages (their generated messages
    and Python packages) and every module file (test helpers import their siblings)."""
    names = {name for name, _ in pkgs.values()}
    for d, dirs, files in os.walk(ROOT):
        dirs[:] = [x for x in dirs if x not in SKIP_DIRS]
        names.update(f[:-3] for f in files if f.endswith('.py'))
        if '__init__.py' in files:
            names.add(os.path.basename(d))
    return names


def owning_package(path, pkgs):
    d = os.path.dirname(path)
    while d.startswith(ROOT):
        if d in pkgs:
            return d
        d = os.path.dirname(d)
    return None


_OWNERS = {}


def dpkg_owners(paths):
    """Looks up the Debian packages owning ``paths`` (and their real paths) with one ``dpkg -S``
    call (dpkg reads its whole file database each time: one call per path took a minute on a
    loaded machine), and remembers them."""
    todo = sorted({q for p in paths for q in (p, os.path.realpath(p))} - set(_OWNERS))
    if todo:
        r = run(['dpkg', '-S'] + todo, timeout=600, capture_output=True, text=True)
        for line in r.stdout.splitlines():
            if ': ' not in line or line.startswith('diversion '):
                continue
            owners, path = line.rsplit(': ', 1)   # "pkg[:arch][, pkg2]: /path"
            if path in todo:
                _OWNERS[path] = {o.strip().split(':')[0] for o in owners.split(',')}
        for path in todo:
            _OWNERS.setdefault(path, None)


def dpkg_owner(path):
    """The Debian packages owning ``path`` (or its real path), or None."""
    dpkg_owners([path])
    return _OWNERS[path] or _OWNERS[os.path.realpath(path)]


def module_file(name):
    spec = importlib.util.find_spec(name)
    if spec is None:
        return None
    if spec.origin and spec.origin not in ('built-in', 'frozen', 'namespace'):
        return spec.origin
    locs = list(spec.submodule_search_locations or [])
    return locs[0] if locs else None


def ros_package(name):
    """True when `name` is a ROS package (its rosdep key is its own name)."""
    return os.path.exists('/usr/share/%s/package.xml' % name)


def _dep_names(field):
    """Package names of a Depends field; of alternatives ``a | b`` only the first, which is the
    one apt installs on a bare machine."""
    names = set()
    for alt in field.split(','):
        choice = alt.split('|')[0].strip()
        if choice:
            names.add(re.split(r'[\s(:]', choice, 1)[0])
    return names


def install_closure():
    """The install list, and every package that a listed package depends on directly.

    One level only, on purpose: what the workspace uses itself is listed, or is a direct
    dependency of a listed package (``python3-rospy`` brings ``python3-genpy``). A deeper chain
    holds by accident (on Debian 12 ``python3-matplotlib`` happens to bring ``g++`` through
    ``python3-fonttools`` and ``python3-scipy``) and breaks when a package's Depends change.
    """
    listed = run([os.path.join(ROOT, 'tools', 'install-deps.sh'), '--list'], timeout=120,
                 check=True, capture_output=True, text=True).stdout.split()
    q = run(['dpkg-query', '-W', '-f=${Package}\t${Provides}\t${Depends}, '
             '${Pre-Depends}\n'], timeout=300, check=True, capture_output=True, text=True)
    depends, providers = {}, {}
    for line in q.stdout.splitlines():
        pkg, provides, deps = line.split('\t')
        depends[pkg] = _dep_names(deps)
        for v in _dep_names(provides):
            providers.setdefault(v, set()).add(pkg)
    covered = set(listed)
    for p in listed:
        for d in depends.get(p, ()):
            covered.add(d)
            covered |= providers.get(d, set())
    return listed, covered


@pytest.fixture(scope='module')
def closure():
    return install_closure()


@functools.lru_cache(maxsize=None)
def third_party_uses():
    """[(file, module)] for every import that is neither stdlib nor the workspace's own."""
    pkgs = packages()
    local = local_modules(pkgs) - {name for name, _ in pkgs.values()}
    uses = []
    for f in python_files():
        for m in sorted(imports(f)):
            if m in sys.stdlib_module_names or m in local:
                continue
            uses.append((f, m))
    files = [module_file(m) for m in {m for _, m in uses} | set(RUN_MODULES)]
    files += [shutil.which(c, path='/usr/bin:/bin') for c in COMMANDS]
    files += ['/usr/share/%s/package.xml' % key for _, deps in pkgs.values() for keys in deps.values()
              for key in keys]
    dpkg_owners([f for f in files if f and os.path.exists(f)])
    return pkgs, uses


def test_the_scan_finds_the_imports_it_must_check():
    _, uses = third_party_uses()
    found = {m for _, m in uses}
    assert {'rospy', 'numpy', 'yaml', 'matplotlib', 'genpy'} <= found
    assert 'os' not in found and 'formation_stabilization.algorithm' not in found


def test_every_import_is_declared_in_its_package_xml():
    pkgs, uses = third_party_uses()
    ws_names = {name for name, _ in pkgs.values()}
    every_declared = set()
    for _, deps in pkgs.values():
        for keys in deps.values():
            every_declared |= keys
    problems = []
    for f, m in uses:
        rel = os.path.relpath(f, ROOT)
        if os.path.basename(f) == 'setup.py':
            continue  # catkin_pkg/setuptools: covered by <buildtool_depend>catkin
        if m in ws_names or ros_package(m):
            key = m
        else:
            path = module_file(m)
            owners = dpkg_owner(path) if path else None
            if not owners:
                problems.append('%s imports %s, which no Debian package installs' % (rel, m))
                continue
            key = sorted(owners)[0]
        pkg = owning_package(f, pkgs)
        if pkg is None:
            if key not in every_declared:
                problems.append('%s imports %s: declare %s in some package.xml' % (rel, m, key))
            continue
        name, deps = pkgs[pkg]
        if key == name:
            continue
        kinds, want = ['exec_depend', 'depend'], 'exec_depend'
        if '%stest%s' % (os.sep, os.sep) in f[len(pkg):]:
            kinds, want = kinds + ['test_depend'], 'test_depend'
        if not any(key in deps.get(k, ()) for k in kinds):
            problems.append('%s imports %s: %s/package.xml needs <%s>%s</%s>' % (
                rel, m, name, want, key, want))
    assert not problems, '\n'.join(problems)


def test_every_imported_module_is_installed_by_the_install_list(closure):
    listed, installed = closure
    pkgs, uses = third_party_uses()
    ws_names = {name for name, _ in pkgs.values()}
    problems = []
    for m in sorted({m for _, m in uses if m not in ws_names} | set(RUN_MODULES)):
        path = module_file(m)
        owners = dpkg_owner(path) if path else None
        if not owners:
            problems.append('%s is imported but no Debian package installs it' % m)
        elif not owners & installed:
            problems.append('%s comes from %s, which tools/install-deps.sh does not install' % (
                m, ', '.join(sorted(owners))))
    assert not problems, '\n'.join(problems)


@pytest.mark.parametrize('command', COMMANDS)
def test_every_command_is_installed_by_the_install_list(closure, command):
    listed, installed = closure
    path = shutil.which(command, path='/usr/bin:/bin')
    assert path, '%s is not installed (needed by the build or the tests)' % command
    owners = dpkg_owner(path)
    assert owners, 'no Debian package owns %s' % path
    assert owners & installed, '%s comes from %s, which tools/install-deps.sh does not install' % (
        command, ', '.join(sorted(owners)))


def test_every_package_xml_dependency_is_installed_by_the_install_list(closure):
    """The reverse direction: what package.xml promises (build, exec and test) is installed."""
    listed, installed = closure
    pkgs = packages()
    ws_names = {name for name, _ in pkgs.values()}
    problems = []
    for d, (name, deps) in sorted(pkgs.items()):
        for kind, keys in sorted(deps.items()):
            for key in sorted(keys - ws_names):
                # A ROS package: the Debian package of its package.xml (often -dev) or its
                # Python one; anything else is a Debian package name (a rosdep key here).
                path = '/usr/share/%s/package.xml' % key
                owners = {key}
                if os.path.exists(path):
                    owners = (dpkg_owner(path) or set()) | {'python3-' + key.replace('_', '-')}
                if not owners & installed:
                    problems.append('%s/package.xml: <%s>%s</%s> is not installed by '
                                    'tools/install-deps.sh' % (name, kind, key, kind))
    assert not problems, '\n'.join(problems)
