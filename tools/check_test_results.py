#!/usr/bin/env python3
"""Fails when a rostest ran no test: the gap catkin_test_results leaves.

    tools/check_test_results.py [--since EPOCH_S] DIR...

rostest writes its test node's result file (rosunit-NAME.xml) empty when it starts the node,
and fills it when the node reports. When the launch under test dies first (a required node
exits, a launch file does not parse), roslaunch kills the test node, the file stays empty,
rostest prints "TESTS: 0 ... RESULT: SUCCESS" and exits 0, and catkin_test_results counts the
run as one passed test. So a launch that cannot start at all passed `make test` (seen
2026-12-24: robot_nodes.launch with one node name for two processes). This reads every
``*.xml`` result under DIR (those modified at or after ``--since``, when given) and fails,
naming each, on a file that is empty or not XML, or a test node's result (rosunit-*.xml) with
no test in it. Exit 0 when every file has at least one test, 1 otherwise.
"""
import argparse
import os
import sys
import xml.etree.ElementTree as ET


def problems(dirs, since=None):
    """[(path, reason)] of every result file that shows no test ran."""
    out = []
    for top in dirs:
        for root, _, files in os.walk(top):
            for name in sorted(files):
                if not name.endswith('.xml'):
                    continue
                path = os.path.join(root, name)
                if since is not None and os.path.getmtime(path) < since:
                    continue
                if os.path.getsize(path) == 0:
                    out.append((path, 'empty: the test node never reported (its launch died first?)'))
                    continue
                try:
                    tree = ET.parse(path).getroot()
                except ET.ParseError as e:
                    out.append((path, 'not XML: %s' % e))
                    continue
                suites = [tree] if tree.tag == 'testsuite' else tree.findall('testsuite')
                tests = sum(len(s.findall('testcase')) for s in suites)
                if name.startswith('rosunit-') and tests == 0:
                    out.append((path, 'no test in it'))
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('dirs', nargs='+')
    ap.add_argument('--since', type=float, help='only files modified at or after this time (s since the epoch)')
    args = ap.parse_args(argv)
    bad = problems(args.dirs, args.since)
    for path, reason in bad:
        print('check_test_results: %s: %s' % (path, reason), file=sys.stderr)
    if bad:
        print('check_test_results: %d result file(s) show no test ran' % len(bad), file=sys.stderr)
    return 1 if bad else 0


if __name__ == '__main__':
    sys.exit(main())
