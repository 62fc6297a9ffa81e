"""Which turtle names roscpp would accept as graph resource names (ROS-free)."""


def name_error(name):
    """Why roscpp's NodeHandle would refuse this turtle name, or None if it is a legal name."""
    def ok(c, first):
        return ('a' <= c <= 'z' or 'A' <= c <= 'Z' or c in '/~' if first
                else 'a' <= c <= 'z' or 'A' <= c <= 'Z' or '0' <= c <= '9' or c in '_/')
    for k, c in enumerate(name):
        if not ok(c, k == 0):
            return ('Character [%s] at element [%d] is not valid in Graph Resource Name [%s].  '
                    'Valid characters are a-z, A-Z, 0-9, / and _.' % (c, k, name))
    return None
