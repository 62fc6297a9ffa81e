"""Unit tests of pose_conv's parameter checks, wherever they are read from."""
from pose_conv.params import check_params


def test_defaults_follow_the_namespace():
    assert check_params(lambda n, d: d, '/turtle2/') == (('world', 'turtle2/base_link', True), [])
    assert check_params(lambda n, d: d, '/') == (('world', 'base_link', True), [])


def test_problems_name_the_parameter_with_its_prefix():
    given = {'frame_id': '', 'child_frame_id': 3, 'publish_tf': 'yes'}
    values, problems = check_params(lambda n, d: given.get(n, d), '/turtle0/', '/turtle0/pose_conv/')
    assert values is None
    assert [p.split()[1] for p in problems] == ['/turtle0/pose_conv/frame_id', '/turtle0/pose_conv/child_frame_id',
                                                '/turtle0/pose_conv/publish_tf']
