"""The launch files: every wrapper declares formation.launch's args with the same defaults, and
the public args of the workspace's interface contract are on every launch file. The contract
(INTERFACE.md) is not in this repository: it is kept in the team's shared folder beside it;
PUBLIC below lists the launch args it names."""
import os
import sys
import xml.etree.ElementTree as ET

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))))
sys.path.insert(0, os.path.join(ROOT, 'tools'))
import sync_launch_args  # noqa: E402
from formation_common.processes import run  # noqa: E402

# The interface contract's "Launch" section (outside the repository): the args users rely on,
# on every launch file
PUBLIC = ('seed', 'config', 'real_time_factor', 'record', 'bag', 'sim', 'safety', 'safety_distance', 'one_process',
          'distributed', 'rviz')


def declared(path):
    return {a.get('name'): a.get('default') for a in ET.parse(path).getroot().findall('arg')}


def test_wrappers_are_in_sync_with_formation_launch():
    r = run([sys.executable, os.path.join(ROOT, 'tools', 'sync_launch_args.py'), '--check'], timeout=120,
            capture_output=True, text=True)
    assert r.returncode == 0, r.stdout + r.stderr


def test_every_launch_file_declares_the_public_args():
    files = sorted(sync_launch_args.WRAPPERS) + [sync_launch_args.FORMATION]
    assert len(files) == 6
    for path in files:
        missing = [a for a in PUBLIC if a not in declared(path)]
        assert not missing, '%s lacks %s' % (path, missing)


def test_contract_defaults():
    """The public args' defaults: safety per robot, one_process, distributed and rviz off."""
    want = {'safety': 'robot', 'safety_distance': '0.5', 'one_process': 'false', 'distributed': 'false',
            'rviz': 'false', 'real_time_factor': '1.0', 'record': 'false', 'sim': 'headless'}
    for path in sorted(sync_launch_args.WRAPPERS) + [sync_launch_args.FORMATION]:
        got = declared(path)
        assert {k: got[k] for k in want} == want, path


def test_a_stale_wrapper_is_caught(tmp_path):
    path = sorted(sync_launch_args.WRAPPERS)[0]
    with open(path) as f:
        text = f.read()
    fresh = sync_launch_args.wrapper_text(path, text, sync_launch_args.public_args())
    assert fresh == text
    args = [(n, '9.9' if n == 'real_time_factor' else d, doc) for n, d, doc in sync_launch_args.public_args()]
    assert sync_launch_args.wrapper_text(path, text, args) != text


def test_a_rostest_added_twice_names_its_tests_by_its_args():
    """A .test file that CMake adds more than once (with other ARGS) runs beside its twin under
    run_tests -j2: a fixed test-name makes both write one result file, and one of them then
    "did not generate test results" (seen: markers.test, turtlesim_client.test, and estop.test,
    added once in a foreach loop)."""
    import glob
    import re
    added = {}
    for cmake in glob.glob(os.path.join(ROOT, '**', 'CMakeLists.txt'), recursive=True):
        if '/build/' in cmake or '/devel/' in cmake:
            continue
        pkg = os.path.dirname(cmake)
        for m in re.finditer(r'add_rostest(?:_gtest)?\(\s*(?:\w+\s+)?(test/[\w.${}]+\.test)([^)]*)\)', open(cmake).read()):
            path = os.path.join(pkg, m.group(1).replace('${PROJECT_NAME}', os.path.basename(pkg)))
            # ARGS with a loop variable (foreach(mode robot false central)): added once per value
            looped = '${' in m.group(2).replace('${PROJECT_NAME}', '')
            added[path] = added.get(path, 0) + (2 if looped else 1)
    twice = [p for p, k in added.items() if k > 1]
    assert len(twice) >= 5, twice     # e2e, robot_names, safety, live, markers, turtlesim_client
    for path in twice:
        for t in ET.parse(path).getroot().iter('test'):
            assert '$(arg ' in t.get('test-name'), '%s: test-name %r is the same for every ARGS' % (
                os.path.relpath(path, ROOT), t.get('test-name'))
