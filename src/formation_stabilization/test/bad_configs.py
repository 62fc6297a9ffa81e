"""Bad formation configurations of the contract, each with the parameter its refusal must
name: shared by the module's pytest and the node's rostest. ROS-free."""
import copy
import os

import yaml

# the report's config
DEFAULT = os.path.join(os.path.dirname(os.path.abspath(__file__)), '..', '..', 'formation_bringup', 'config',
                       'default.yaml')


def default_config():
    with open(DEFAULT) as f:
        return yaml.safe_load(f)


def bad_configs():
    """Yields (case, config, parameter) for every refusal."""
    base = default_config()
    for case, mutate, param in CASES:
        cfg = copy.deepcopy(base)
        mutate(cfg)
        yield case, cfg, param


NAN = float('nan')


def without(key):
    def f(c):
        del c[key]
    return f


def setter(key, value):
    def f(c):
        c[key] = value
    return f


def _adj(**cells):
    def f(c):
        for k, v in cells.items():
            i, j = int(k[1]), int(k[2])
            c['adjacency'][i][j] = v
    return f


def _disconnected(c):
    c['adjacency'] = [[0, 1, 0, 0], [1, 0, 0, 0], [0, 0, 0, 1], [0, 0, 1, 0]]


def _line_rows(rows):
    def f(c):
        c['formations']['line'] = rows
    return f


# (case, mutation of the default config, parameter the message must name)
CASES = [
    ('missing agents', without('agents'), '~agents'),
    ('missing adjacency', without('adjacency'), '~adjacency'),
    ('missing formations', without('formations'), '~formations'),
    ('missing formation', without('formation'), '~formation'),
    ('agents not a list', setter('agents', 'turtle0'), '~agents'),
    ('duplicate agents', setter('agents', ['turtle0', 'turtle0', 'turtle2', 'turtle3']), '~agents'),
    ('adjacency 3 rows', lambda c: c['adjacency'].pop(), '~adjacency'),
    ('adjacency 3 columns', lambda c: [r.pop() for r in c['adjacency']], '~adjacency'),
    ('adjacency ragged', lambda c: c['adjacency'][1].pop(), '~adjacency'),
    ('adjacency non-numeric', _adj(a01='heavy'), '~adjacency'),
    ('adjacency non-finite', _adj(a01=NAN), '~adjacency'),
    ('adjacency negative', _adj(a01=-0.5), '~adjacency'),
    ('adjacency diagonal', _adj(a22=1.0), '~adjacency'),
    ('no globally reachable node', _disconnected, '~adjacency'),
    ('h zero', setter('h', 0.0), '~h'),
    ('h one', setter('h', 1.0), '~h'),
    ('h above one', setter('h', 1.5), '~h'),
    ('h not a number', setter('h', 'fast'), '~h'),
    ('h non-finite', setter('h', NAN), '~h'),
    ('rate zero', setter('rate', 0.0), '~rate'),
    ('rate negative', setter('rate', -10.0), '~rate'),
    ('theta non-finite', setter('theta', float('inf')), '~theta'),
    ('reached_tolerance zero', setter('reached_tolerance', 0.0), '~reached_tolerance'),
    ('unknown active formation', setter('formation', 'hexagon'), '~formation'),
    ('formation 3 rows', _line_rows([[0, 0], [1, 1], [2, 2]]), '~formations/line'),
    ('formation 5 rows', _line_rows([[0, 0], [1, 1], [2, 2], [3, 3], [4, 4]]), '~formations/line'),
    ('formation non-finite', _line_rows([[0, 0], [1, NAN], [2, 2], [3, 3]]), '~formations/line'),
    ('formation not planar', _line_rows([[0, 0, 0], [1, 1, 1], [2, 2, 2], [3, 3, 3]]), '~formations/line'),
    ('formations empty', setter('formations', {}), '~formations'),
    ('workspace wrong length', setter('workspace', [0.0, 0.0, 11.0]), '~workspace'),
    ('workspace inverted', setter('workspace', [5.0, 0.0, 1.0, 11.0]), '~workspace'),
    ('workspace non-finite', setter('workspace', [0.0, 0.0, NAN, 11.0]), '~workspace'),
    ('stale_timeout zero', setter('stale_timeout', 0.0), '~stale_timeout'),
    ('frame_id empty', setter('frame_id', ''), '~frame_id'),
    ('robot_poses private', setter('robot_poses', '~robot_poses'), '~robot_poses'),
    ('robot_poses not a string', setter('robot_poses', 3), '~robot_poses'),
    ('formation larger than the arena', _line_rows([[0, 0], [10, 10], [20, 20], [30, 30]]), '~formations/line'),
    ('safety_distance negative', setter('safety_distance', -0.5), '~safety_distance'),
    ('slots closer than the safety distance',
     lambda c: (c.update(safety_distance=0.5), _line_rows([[0, 0], [0.3, 0.3], [2, 2], [3, 3]])(c)),
     '~formations/line'),
]
