"""tools/check_test_results.py: a rostest whose launch died before its test node reported left
an empty result file that catkin_test_results counts as a pass; this gate does not."""
import os
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))))
sys.path.insert(0, os.path.join(ROOT, 'tools'))
import check_test_results  # noqa: E402
from formation_common.processes import run  # noqa: E402

PASSED = ('<?xml version="1.0" encoding="utf-8"?>\n<testsuite errors="0" failures="0" name="s" tests="1" time="1.0">'
          '<testcase classname="__main__.T" name="test_a" time="1.0" /></testsuite>\n')
NONE = '<?xml version="1.0" encoding="utf-8"?>\n<testsuite errors="0" failures="0" name="s" tests="0" time="0.0"></testsuite>\n'
PYTEST = ('<?xml version="1.0" encoding="utf-8"?><testsuites><testsuite name="pytest" tests="1">'
          '<testcase classname="t" name="test_b" time="0.1" /></testsuite></testsuites>')


def write(d, name, text):
    os.makedirs(d, exist_ok=True)
    with open(os.path.join(d, name), 'w') as f:
        f.write(text)


def test_results_with_tests_pass(tmp_path):
    write(str(tmp_path / 'pkg'), 'rosunit-a.xml', PASSED)
    write(str(tmp_path / 'pkg'), 'rostest-a.xml', PASSED)
    write(str(tmp_path / 'unit'), 'pytest.xml', PYTEST)
    assert check_test_results.problems([str(tmp_path)]) == []
    assert run([sys.executable, os.path.join(ROOT, 'tools', 'check_test_results.py'), str(tmp_path)], 60.0).returncode == 0


def test_an_empty_or_testless_result_fails_naming_it(tmp_path):
    d = str(tmp_path / 'pkg')
    write(d, 'rosunit-ok.xml', PASSED)
    write(d, 'rosunit-died.xml', '')          # what rostest leaves when the launch died first
    write(d, 'rosunit-none.xml', NONE)
    write(d, 'rostest-torn.xml', '<testsuite')
    got = {os.path.basename(p): why for p, why in check_test_results.problems([str(tmp_path)])}
    assert set(got) == {'rosunit-died.xml', 'rosunit-none.xml', 'rostest-torn.xml'}
    assert 'empty' in got['rosunit-died.xml'] and 'no test' in got['rosunit-none.xml'] and 'not XML' in got['rostest-torn.xml']
    r = run([sys.executable, os.path.join(ROOT, 'tools', 'check_test_results.py'), str(tmp_path)], 60.0,
            capture_output=True, text=True)
    assert r.returncode == 1 and 'rosunit-died.xml' in r.stderr and '3 result file(s)' in r.stderr


def test_since_leaves_older_files_out(tmp_path):
    d = str(tmp_path / 'pkg')
    write(d, 'rosunit-old.xml', '')
    old = time.time() - 100.0
    os.utime(os.path.join(d, 'rosunit-old.xml'), (old, old))
    assert check_test_results.problems([str(tmp_path)], since=time.time() - 10.0) == []
    assert len(check_test_results.problems([str(tmp_path)])) == 1
