"""Unit tests of the turtle name check: what roscpp's graph resource names accept."""
from headless_turtlesim.names import name_error


def test_legal_names():
    for name in ['turtle1', 'alice', 'A_b/c9', '/abs/turtle', '~private', 'x']:
        assert name_error(name) is None, name


def test_illegal_names_say_which_character():
    assert name_error('9lives') == ('Character [9] at element [0] is not valid in Graph Resource Name '
                                    '[9lives].  Valid characters are a-z, A-Z, 0-9, / and _.')
    assert 'Character [ ] at element [3]' in name_error('has space')
    assert 'Character [_] at element [0]' in name_error('_x')
    assert 'Character [~] at element [1]' in name_error('a~b')
    assert 'Character [-] at element [1]' in name_error('a-b')
