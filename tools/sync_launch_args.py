#!/usr/bin/env python3
"""Writes formation.launch's args, with their defaults and docs, into the launch files that wrap
it (square.launch, line.launch, launch/series{1,2,3}.launch), so that an <include> of any of them
may set every arg: roslaunch XML has no way to inherit an include's declarations.

    /usr/bin/python3 tools/sync_launch_args.py          # rewrite the wrappers' arg lines
    /usr/bin/python3 tools/sync_launch_args.py --check  # exit 1 when a wrapper is out of date

The wrappers' own values (the formation, a series' seed, bag and snapshot paths) are in WRAPPERS.
tools/test/unit/test_launch_files.py runs --check.
"""
import os
import re
import sys
import xml.etree.ElementTree as ET

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
LAUNCH = os.path.join(ROOT, 'src', 'formation_stabilization', 'launch')   # the entry points
FORMATION = os.path.join(ROOT, 'src', 'formation_bringup', 'launch', 'formation.launch')
NOT_PUBLIC = ('formation', 'default_config')   # set by each wrapper, or internal
EXIT = ('exit_when_done', 'true', 'the launch ends after the scenario summary')


def _own(name):
    return {'bag': '$(env HOME)/.ros/%s.bag' % name, 'snapshot_path': '$(env HOME)/.ros/%s.png' % name}


WRAPPERS = {os.path.join(LAUNCH, 'square.launch'): (_own('square'), ()),
            os.path.join(LAUNCH, 'line.launch'): (_own('line'), ())}
for _n in (1, 2, 3):
    WRAPPERS[os.path.join(ROOT, 'launch', 'series%d.launch' % _n)] = (dict(_own('series%d' % _n), seed=str(_n)), (EXIT,))

ARG_LINE = re.compile(r'^  <arg name="[^"]+" default="[^"]*"( doc="[^"]*")?/>\n', re.M)


def public_args(path=FORMATION):
    """[(name, default, doc)] of the args formation.launch lets a user set."""
    root = ET.parse(path).getroot()
    return [(a.get('name'), a.get('default'), a.get('doc') or '') for a in root.findall('arg')
            if a.get('default') is not None and a.get('name') not in NOT_PUBLIC]


def wrapper_text(path, text, args):
    """``text`` of the wrapper at ``path`` with its arg lines rewritten from ``args``."""
    own, extra = WRAPPERS[path]
    lines = ''.join('  <arg name="%s" default="%s" doc="%s"/>\n' % (n, own.get(n, d), doc)
                    for n, d, doc in list(args) + list(extra))
    body = ARG_LINE.sub('', text)
    at = body.index('  <include')
    return body[:at] + lines + body[at:]


def main(argv):
    check = '--check' in argv
    args = public_args()
    stale = []
    for path in sorted(WRAPPERS):
        with open(path) as f:
            text = f.read()
        new = wrapper_text(path, text, args)
        if new != text:
            stale.append(os.path.relpath(path, ROOT))
            if not check:
                with open(path, 'w') as f:
                    f.write(new)
    if check and stale:
        print('out of date with formation.launch: %s (run tools/sync_launch_args.py)' % ', '.join(stale))
        return 1
    return 0


if __name__ == '__main__':
    sys.exit(main(sys.argv[1:]))
