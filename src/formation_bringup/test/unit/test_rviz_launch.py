"""rviz:=true on every launch file starts formation_markers and rviz with the workspace's config,
and that config shows world, the tf frames and every namespace of the markers."""
import os
import sys

import pytest
import roslaunch.config   # a dependency (package.xml): missing, the module fails, it is not skipped
import rospkg
import yaml

from formation_stabilization import markers

PKG = os.path.abspath(os.path.join(os.path.dirname(__file__), '..', '..'))
WS = os.path.abspath(os.path.join(PKG, '..', '..'))
RVIZ = os.path.join(PKG, 'rviz', 'formation.rviz')
ENTRY = os.path.join(WS, 'src', 'formation_stabilization', 'launch')   # square.launch, line.launch
LAUNCH_FILES = [os.path.join(ENTRY, f) for f in ('square.launch', 'line.launch')] + \
               [os.path.join(PKG, 'launch', 'formation.launch')] + \
               [os.path.join(WS, 'launch', 'series%d.launch' % k) for k in (1, 2, 3)]


def load_launch(path, *args):
    """The roslaunch config of ``path`` with ``args`` (name:=value), as roslaunch would build it.
    The workspace not sourced is a failure, not a skip (pytest would exit 0 having tested nothing)."""
    try:
        rospkg.RosPack().get_path('formation_stabilization')
    except rospkg.ResourceNotFound:
        pytest.fail('the workspace is not sourced (source devel/setup.bash): no formation_stabilization '
                    'on ROS_PACKAGE_PATH=%r' % os.environ.get('ROS_PACKAGE_PATH'))
    saved = sys.argv
    sys.argv = ['roslaunch', path] + list(args)
    try:
        return roslaunch.config.load_config_default([path], None, verbose=False)
    finally:
        sys.argv = saved


def nodes(cfg):
    return {n.name: n for n in cfg.nodes}


@pytest.mark.parametrize('path', LAUNCH_FILES, ids=os.path.basename)
def test_rviz_true_starts_rviz_with_the_workspace_config_and_the_markers(path):
    cfg = load_launch(path, 'rviz:=true')
    ns = nodes(cfg)
    assert ns['rviz'].package == 'rviz' and ns['rviz'].type == 'rviz'
    assert ns['rviz'].args.split() == ['-d', RVIZ]
    assert (ns['formation_markers'].package, ns['formation_markers'].type) == \
        ('formation_stabilization', 'formation_markers')
    # the markers read the config where the formation node has it: loaded once
    assert not [p for p in cfg.params if p.startswith('/formation_markers/') and p != '/formation_markers/safety_distance']
    assert '/formation_stabilization/adjacency' in cfg.params
    # the safety filter is on by default: its circles, half the default distance apart
    assert cfg.params['/formation_markers/safety_distance'].value == 0.5


@pytest.mark.parametrize('path', [LAUNCH_FILES[0], LAUNCH_FILES[3]], ids=os.path.basename)
def test_rviz_is_off_by_default(path):
    ns = nodes(load_launch(path))
    assert 'rviz' not in ns and 'formation_markers' not in ns


def test_with_the_safety_filter_the_markers_draw_its_circles():
    cfg = load_launch(LAUNCH_FILES[0], 'rviz:=true', 'safety:=true', 'safety_distance:=0.7')
    assert cfg.params['/formation_markers/safety_distance'].value == 0.7


def test_without_the_safety_filter_no_circles():
    cfg = load_launch(LAUNCH_FILES[0], 'rviz:=true', 'safety:=false')
    assert '/formation_markers/safety_distance' not in cfg.params


@pytest.fixture(scope='module')
def rviz_config():
    with open(RVIZ) as f:
        return yaml.safe_load(f)


def displays(cfg):
    return {d['Class']: d for d in cfg['Visualization Manager']['Displays']}


def test_rviz_config_fixed_frame_is_world(rviz_config):
    assert rviz_config['Visualization Manager']['Global Options']['Fixed Frame'] == 'world'


def test_rviz_config_shows_every_tf_frame(rviz_config):
    tf = displays(rviz_config)['rviz/TF']
    assert tf['Enabled'] is True and tf['Frames']['All Enabled'] is True


def test_rviz_config_shows_every_marker_namespace(rviz_config):
    m = displays(rviz_config)['rviz/MarkerArray']
    assert m['Enabled'] is True
    assert m['Marker Topic'] == '/formation_markers/markers'
    assert m['Namespaces'] == {ns: True for ns in markers.NAMESPACES}


def test_rviz_config_looks_down_on_the_whole_world(rviz_config):
    from headless_turtlesim.kinematics import WORLD
    view = rviz_config['Visualization Manager']['Views']['Current']
    assert view['Class'] == 'rviz/TopDownOrtho'
    assert view['X'] == pytest.approx(WORLD / 2, abs=0.01) and view['Y'] == pytest.approx(WORLD / 2, abs=0.01)
    # the world fits the window's height less the panels' ~200 px, at Scale pixels per metre
    assert WORLD * view['Scale'] <= rviz_config['Window Geometry']['Height'] - 200
