#!/usr/bin/env python3
"""Distributed mode across hosts against the same team on one host (root; by hand, not in make
bench: it needs network namespaces). Each run is tools/test_hosts.py's hosts.test without the
faults, from the same seeds: four robots (the report's config) and eight (config/eight.yaml), on
their own hosts and all on the lab computer (still started over ssh, the same launch). Then one
four-host run with the faults, for what a cut link costs. Writes bench/hosts.md and
bench/hosts.json (the date, cores and load with the figures).

    sudo /usr/bin/python3 bench/hosts.py [--seeds 1,2,3] [--seeds8 5,6,4]
"""
import argparse
import datetime
import json
import os
import statistics
import subprocess
import sys
import tempfile

import yaml

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)


def one(n, seed, one_host, faults=False):
    """The figures of one hosts.test run (None if it failed)."""
    out = tempfile.mkdtemp(prefix='bench-hosts.')
    cmd = [sys.executable, os.path.join(ROOT, 'tools', 'test_hosts.py'), '--robots', str(n), '--seed', str(seed),
           '--faults', 'on' if faults else 'off', '--results', out] + (['--one-host'] if one_host else [])
    p = subprocess.run(cmd, capture_output=True, text=True, timeout=1200)
    name = '%s%d' % ('one_host' if one_host else 'hosts', n)
    path = os.path.join(out, 'figures-%s.yaml' % name)
    print('%s seed %d: %s' % (name, seed, 'pass' if p.returncode == 0 else 'FAIL'), flush=True)
    if p.returncode != 0 or not os.path.exists(path):
        sys.stderr.write(p.stdout[-3000:] + p.stderr[-2000:])
        return None
    with open(path) as f:
        return yaml.safe_load(f)


def spread(values):
    return {'median': round(statistics.median(values), 2), 'min': round(min(values), 2), 'max': round(max(values), 2),
            'runs': len(values)}


def main():
    ap = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    ap.add_argument('--seeds', default='1,2,3', help='seeds of the four-robot runs')
    ap.add_argument('--seeds8', default='5,6,4', help='seeds of the eight-robot runs (eight.yaml reaches the '
                    'octagon from 1, 4, 5, 6)')
    a = ap.parse_args()
    if os.geteuid() != 0:
        sys.stderr.write('bench/hosts.py: needs root (network namespaces)\n')
        return 2
    load = os.getloadavg()
    rows = {}
    for n, seeds in ((4, a.seeds), (8, a.seeds8)):
        for one_host in (False, True):
            runs = [one(n, int(s), one_host) for s in seeds.split(',') if s]
            ok = [r for r in runs if r]
            key = '%d robots, %s' % (n, 'one host' if one_host else '%d hosts' % n)
            rows[key] = {'seeds': seeds, 'failed': len(runs) - len(ok)}
            if ok:
                rows[key]['sim_s'] = spread([r['first_formation']['sim_s'] for r in ok])
                rows[key]['wall_s'] = spread([r['first_formation']['wall_s'] for r in ok])
                if not one_host:
                    per = [v for r in ok for v in r['links'].values()]
                    rows[key]['link'] = {k: round(statistics.mean(v[k] for v in per), 1)
                                         for k in ('robot_sent_kB_s', 'robot_received_kB_s', 'packets_s')}
    faults = one(4, int(a.seeds.split(',')[0]), False, faults=True)
    result = {'date': datetime.datetime.now().isoformat(timespec='seconds'), 'cores': os.cpu_count(),
              'load_before': [round(x, 2) for x in load], 'rows': rows, 'faults': faults}
    with open(os.path.join(HERE, 'hosts.json'), 'w') as f:
        json.dump(result, f, indent=1, sort_keys=True)
    lines = ['# Across hosts against one host', '',
             'Written by `sudo /usr/bin/python3 bench/hosts.py` (%s, %d cores, load %s before). Each run is '
             "`make test-hosts`' hosts.test without the faults: the headless simulator at real time on the lab "
             'computer (`machines.launch sim:=headless`, pace 0), every robot\'s nodes started over ssh by '
             'machines.launch, on its own network-namespace host or all on the lab computer; the same seeds '
             'for both. Time to the first formation (shape error under 0.1 m, held 1 s) from the coordinator\'s '
             'start, simulated s; link rates at the lab\'s end of each robot\'s link over the whole run.'
             % (result['date'], result['cores'], ' '.join(map(str, result['load_before']))), '',
             '| team | seeds | time to formation, sim s (median, min–max) | wall s (median) | per robot link: sent / received kB/s, packets/s |',
             '|---|---|---|---|---|']
    for key, r in rows.items():
        if 'sim_s' not in r:
            lines.append('| %s | %s | every run failed | | |' % (key, r['seeds']))
            continue
        link = r.get('link')
        lines.append('| %s | %s | %.1f (%.1f–%.1f)%s | %.1f | %s |' % (
            key, r['seeds'], r['sim_s']['median'], r['sim_s']['min'], r['sim_s']['max'],
            ', %d failed' % r['failed'] if r['failed'] else '', r['wall_s']['median'],
            '%.1f / %.1f, %d' % (link['robot_sent_kB_s'], link['robot_received_kB_s'], link['packets_s']) if link else '—'))
    if faults:
        cut = faults.get('link_cut', {})
        bad = faults.get('bad_link', {})
        wrong = faults.get('wrong_ros_ip', {})
        lines += ['', '## What a fault costs (four robots on four hosts, seed %s)' % a.seeds.split(',')[0], '',
                  '- **A link cut** (%s, %.1f s down, during the switch to the %s): the lab\'s emergency stop '
                  'tripped %.2f s after the cut (its robot_pose silent there; pose_timeout 1 s), its neighbours named '
                  'it silent and stopped their goals %s s after the cut (stale_timeout 2 s); the stop ended by itself '
                  '%.2f s after the link came back (estop_auto_release) and the %s was reached %.1f s after the '
                  'return, nothing restarted.' % (
                      cut.get('robot'), cut.get('down_s', 0), cut.get('formation'), cut.get('cut_to_emergency_stop_s', 0),
                      ', '.join('%s %.2f' % kv for kv in sorted(cut.get('cut_to_neighbours_stopped_s', {}).items())),
                      cut.get('return_to_emergency_stop_released_s', 0), cut.get('formation'),
                      cut.get('return_to_formation_reached_s', 0)),
                  '- **A bad link** (%s, %.0f ms each way, %.0f %% loss each way): the %s reached in %.1f wall s; '
                  'the emergency stop tripped %s times on the way (TCP resending a lost segment holds the robot\'s '
                  'poses back for a second or more) and ended by itself each time (%s).' % (
                      bad.get('robot'), 1000 * bad.get('delay_s', 0), 100 * bad.get('loss', 0), bad.get('formation'),
                      bad.get('wall_s', 0), bad.get('emergency_stops', '?'), bad.get('emulator', '')),
                  '- **A wrong ROS_IP** (%s, %s): the launch failed after %.1f s with `%s`.' % (
                      wrong.get('robot'), wrong.get('ros_ip'), wrong.get('failed_after_s', 0),
                      wrong.get('message', '').split('robot_env.sh: ', 1)[-1]),
                  '- Closest approach of two robots over the whole run: %.3f m (safety distance 0.5 m).'
                  % faults.get('closest_approach_m', float('nan'))]
    with open(os.path.join(HERE, 'hosts.md'), 'w') as f:
        f.write('\n'.join(lines) + '\n')
    print('\n'.join(lines))
    return 0


if __name__ == '__main__':
    sys.exit(main())
