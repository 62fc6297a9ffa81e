"""Unit tests of configuration validation: every refusal of the contract names its parameter."""
import math
import re

import numpy as np
import pytest
from hypothesis import given

from bad_configs import bad_configs, default_config
from formation_stabilization import config
from test_algorithm import unrooted_digraphs

CASES = list(bad_configs())


def test_default_is_the_report():
    cfg = config.from_params(default_config(), dim=2)
    assert cfg.agents == ['turtle0', 'turtle1', 'turtle2', 'turtle3']
    assert np.allclose(cfg.adjacency, (np.ones((4, 4)) - np.eye(4)) / 3)
    assert np.allclose(cfg.adjacency.sum(axis=1), 1.0)       # D_out = I_4, as the report sets it
    assert cfg.h == 0.25 and cfg.theta == 0.0 and cfg.formation == 'square'
    assert cfg.formations['square'].tolist() == [[0, 0], [0, 3], [3, 3], [3, 0]]
    assert cfg.formations['line'].tolist() == [[0, 0], [1, 1], [2, 2], [3, 3]]
    assert cfg.anchors == []


@pytest.mark.parametrize('case, params, param', CASES, ids=[c[0] for c in CASES])
def test_refusal_names_the_parameter(case, params, param):
    with pytest.raises(config.ConfigError) as e:
        config.from_params(params, dim=2)
    assert str(e.value).startswith(param + ':')
    assert e.value.reason


@given(a=unrooted_digraphs())
def test_graphs_without_a_globally_reachable_node_are_refused(a):
    n = a.shape[0]
    params = {'agents': ['a%d' % i for i in range(n)], 'adjacency': a.tolist(),
              'formations': {'f': np.zeros((n, 2)).tolist()}, 'formation': 'f'}
    with pytest.raises(config.ConfigError, match='globally reachable'):
        config.from_params(params)


def test_any_dimension_without_dim():
    params = default_config()
    params['formations'] = {'tetra': [[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]]}
    params['formation'] = 'tetra'
    assert config.from_params(params).formations['tetra'].shape == (4, 3)


def test_anchor_is_reported():
    params = default_config()
    params['adjacency'][0] = [0, 0, 0, 0]
    assert config.from_params(params).anchors == ['turtle0']


def test_flat_formation():
    assert config.flat_formation([0, 0, 1, 0, 1, 1, 0, 1], 4, 2).tolist() == [[0, 0], [1, 0], [1, 1], [0, 1]]
    with pytest.raises(config.ConfigError, match='expected 8'):
        config.flat_formation([0, 1], 4, 2)
    with pytest.raises(config.ConfigError, match='not finite'):
        config.flat_formation([0] * 7 + [float('nan')], 4, 2)


def test_booleans_are_not_numbers():
    with pytest.raises(config.ConfigError, match='~h'):
        config.number('h', True, above=0.0, below=1.0)


def test_pose_problem():
    """The one pose check of the formation node, the coordinator and formation_agent."""
    assert config.pose_problem(1.0, 2.0, 'world', 'world', (0, 0, 11, 11)) is None
    assert config.pose_problem(11.0, 0.0, 'world', 'world', (0, 0, 11, 11)) is None   # the edge is inside
    assert config.pose_problem(float('nan'), 2.0, 'world', 'world', None) == (
        'non-finite', 'a non-finite position (nan, 2.0)')
    assert config.pose_problem(1.0, float('inf'), 'world', 'world', None)[0] == 'non-finite'
    assert config.pose_problem(12.0, 2.0, 'world', 'world', (0, 0, 11, 11)) == (
        'workspace', '(12.000, 2.000): outside the workspace [0, 0, 11, 11]')
    assert config.pose_problem(2.0, -0.1, 'world', 'world', (0, 0, 11, 11))[0] == 'workspace'
    # a workspace that is not square: y is checked against ymax, x against xmax
    assert config.pose_problem(1.0, 7.0, 'world', 'world', (0, 0, 10, 5))[0] == 'workspace'
    assert config.pose_problem(7.0, 1.0, 'world', 'world', (0, 0, 10, 5)) is None
    assert config.pose_problem(7.0, 1.0, 'world', 'world', (0, 0, 5, 10))[0] == 'workspace'
    assert config.pose_problem(1.0, 2.0, 'map', 'world', None) == ('frame', "frame 'map': expected 'world'")
    # every kind is one of POSE_FAULTS (the formation node throttles each on its own)
    assert {config.pose_problem(*a)[0] for a in [(math.nan, 0, 'w', 'w', None), (5, 5, 'w', 'w', (0, 0, 1, 1)),
                                                 (0, 0, 'm', 'w', None)]} == set(config.POSE_FAULTS)


def test_requested_formation():
    cfg = config.from_params(default_config(), dim=2)
    (name, z), why = config.requested_formation(cfg, 'line', [], 2)
    assert why is None and name == 'line' and z.tolist() == [[0, 0], [1, 1], [2, 2], [3, 3]]
    (name, z), why = config.requested_formation(cfg, '', [0, 0, 1, 0, 1, 1, 0, 1], 2)
    assert why is None and name == 'custom' and z.tolist() == [[0, 0], [1, 0], [1, 1], [0, 1]]
    got, why = config.requested_formation(cfg, 'hexagon', [], 2)
    assert got is None and why == "name: unknown formation 'hexagon' (known: line, square)"
    got, why = config.requested_formation(cfg, '', [1.0], 2)
    assert got is None and why.startswith('positions: has 1 values, expected 8')
    got, why = config.requested_formation(cfg, '', [0] * 7 + [float('nan')], 2)
    assert got is None and why.startswith('positions:') and 'not finite' in why


WORLD = (0.0, 0.0, 11.088889, 11.088889)     # turtlesim's, the default config's workspace


def test_a_formation_that_fits_no_rotation_is_refused_with_its_sizes():
    cfg = default_config()
    cfg['formations']['square'] = [[0, 0], [0, 30], [30, 30], [30, 0]]    # the 30 m square
    with pytest.raises(config.ConfigError) as e:
        config.from_params(cfg, dim=2)
    msg = str(e.value)
    assert msg.startswith('~formations/square: does not fit the arena at any rotation: 30.00 m x 30.00 m')
    assert '11.09 m x 11.09 m leaves 10.19 m x 10.19 m with 0.45 m from each wall' in msg


def test_a_formation_that_fits_only_turned_is_accepted():
    room = WORLD[2] - 2 * config.WALL_MARGIN                # 10.19 m; its diagonal 14.41 m
    line = np.array([[0, 0], [4.6, 0], [9.2, 0], [14.0, 0]])
    assert config.fit_problem(line, WORLD) is None          # 14 m: fits along the diagonal only
    assert config.fit_problem(line * 15.2 / 14.0, WORLD)   # 15.2 m: no rotation fits
    square = np.array([[0, 0], [0, room], [room, room], [room, 0]])
    assert config.fit_problem(square, WORLD) is None        # exactly the room: fits
    assert config.fit_problem(square * 1.01, WORLD)
    assert config.fit_problem(square * 100, None) is None   # no workspace: nothing to fit


def test_goals_are_clamped_the_wall_margin_inside_the_arena():
    m = config.WALL_MARGIN
    goals = np.array([[-3.0, 5.0], [5.0, 0.1], [12.0, 20.0], [5.0, 6.0]])
    got = config.clamp_goals(goals, WORLD)
    assert np.allclose(got, [[m, 5.0], [5.0, m], [WORLD[2] - m, WORLD[3] - m], [5.0, 6.0]])
    assert np.allclose(config.clamp_goals(goals[0], WORLD), [m, 5.0])      # one goal
    assert config.clamp_goals(goals, None) is goals                          # no workspace
    assert np.allclose(goals[0], [-3.0, 5.0])                                # not changed in place


def test_a_requested_formation_must_fit_too():
    cfg = config.from_params(default_config(), dim=2)
    got, why = config.requested_formation(cfg, '', [0, 0, 0, 30, 30, 30, 30, 0], 2)
    assert got is None and why.startswith('positions: does not fit the arena at any rotation: 30.00 m x 30.00 m')


def test_slots_closer_than_the_safety_distance_are_refused_naming_the_pair():
    cfg = default_config()
    cfg['safety_distance'] = 0.5
    ang = 2 * np.pi * np.arange(100) / 100
    cfg['agents'] = ['turtle%d' % i for i in range(100)]
    cfg['adjacency'] = ((np.ones((100, 100)) - np.eye(100)) / 99).tolist()
    cfg['formations'] = {'circle': (3.0 * np.column_stack((np.cos(ang), np.sin(ang)))).tolist()}
    cfg['formation'] = 'circle'
    with pytest.raises(config.ConfigError) as e:
        config.from_params(cfg, dim=2)
    assert re.match(r'~formations/circle: the slots of turtle\d+ and turtle\d+ are 0.19 m apart, '
                    r'under the safety distance 0.50 m: ', str(e.value))
    cfg['safety_distance'] = 0.0                              # no filter: any spacing
    assert config.from_params(cfg, dim=2).warnings == []


def test_crowded_slots_are_warned_of_and_spread_ones_pass():
    z = np.array([[0, 0], [0.94, 0], [3, 0], [3, 3]])
    names = ['a', 'b', 'c', 'd']
    why, warn = config.spacing_problem(z, names, 0.5)
    assert why is None and warn.startswith('the slots of a and b are 0.94 m apart, under twice the safety '
                                           'distance (1.00 m)')
    assert config.spacing_problem(z, names, 0.4) == (None, None)      # 0.94 >= 0.8
    assert config.spacing_problem(z, names, 0.0) == (None, None)      # no filter
    assert config.spacing_problem(z, names, 0.95)[0].startswith('the slots of a and b are 0.94 m apart')
    assert config.closest_slots(z[::-1]) == (pytest.approx(0.94), 2, 3)
    cfg = default_config()
    cfg['safety_distance'] = 0.8                              # the line's slots are 1.41 m apart
    got = config.from_params(cfg, dim=2)
    assert got.safety_distance == 0.8
    assert got.warnings == ["formation 'line': the slots of turtle0 and turtle1 are 1.41 m apart, under "
                            "twice the safety distance (1.60 m): the filter will not let two robots this "
                            "close both turn on the spot, so reaching this formation may take long or "
                            "stall (spread it to 1.60 m)"]
    assert config.from_params(default_config(), dim=2).warnings == []    # no filter given: none


def test_a_requested_formation_must_be_spaced_for_the_filter():
    cfg = default_config()
    cfg['safety_distance'] = 0.5
    cfg = config.from_params(cfg, dim=2)
    got, why = config.requested_formation(cfg, '', [0, 0, 0.4, 0, 3, 0, 3, 3], 2)
    assert got is None and why.startswith('positions: the slots of turtle0 and turtle1 are 0.40 m apart')
    (name, z), why = config.requested_formation(cfg, '', [0, 0, 0.6, 0, 3, 0, 3, 3], 2)
    assert why is None and name == 'custom'                  # crowded, allowed: the node warns


def test_requested_rotation():
    assert config.requested_rotation(0.5) == (0.5, None)
    assert config.requested_rotation(-3) == (-3.0, None)
    assert config.requested_rotation(float('nan')) == (None, 'theta: must be finite, got nan')
    assert config.requested_rotation(float('inf'))[1] == 'theta: must be finite, got inf'


def test_the_clamp_warning_names_the_goals_the_workspace_and_the_margin():
    text = config.clamp_warning('turtle1: goal', (0.0, 0.0, 11.0, 11.0))
    assert text.startswith('turtle1: goal outside the workspace [0.0, 0.0, 11.0, 11.0]')
    assert 'within 0.45 m of a wall: clamped 0.45 m inside' in text
