"""ROS-free naming of the robot-side nodes hosted by the one-process ``robot_nodes`` node.

A pose_conv and a first_turn_then_move run separately each live in the agent's namespace
(``/turtle2/``), resolve their relative topic names there (``pose`` -> ``/turtle2/pose``),
take launch-file remaps of those names, and read their private parameters under their node name
(``/turtle2/pose_conv/frame_id``). Hosted together in one process, each agent's objects get the
same names fully resolved from here, so that nothing outside can tell the two apart.
"""
from formation_common import params as checks

# Each hosted node's relative names (topics, then services) as the separate node uses them.
TOPICS = {
    'pose_conv': ('pose', 'robot_pose'),
    'first_turn_then_move': ('robot_pose', 'goal', 'cmd_vel'),
}
SERVICES = {'pose_conv': (), 'first_turn_then_move': ('set_enabled',)}
TICKS = ('shared', 'per_agent')
# What feeds the hosted pose_convs (robot_nodes' ~pose_source, the launch files' pose_source:=):
# each its turtle's /<agent>/pose, or all of them the one /team_poses.
POSE_SOURCES = ('pose', 'team_poses')


def agent_namespace(agent):
    """'/turtle2/' for agent 'turtle2'."""
    return '/%s/' % agent


def private_prefix(agent, node):
    """Where the separate node ``node`` of ``agent`` reads its ``~`` parameters:
    '/turtle2/pose_conv/'."""
    return '%s%s/' % (agent_namespace(agent), node)


def topic_names(agent, node, remap=None):
    """{relative name: resolved name} of ``node``'s topics for ``agent``, after ``remap``
    ({relative name: relative name}, as a launch file's <remap> inside the agent's group)."""
    remap = remap or {}
    ns = agent_namespace(agent)
    return {name: ns + remap.get(name, name) for name in TOPICS[node]}


def service_names(agent, node):
    """{relative private name: resolved name}: 'set_enabled' -> '/turtle2/first_turn_then_move/set_enabled'."""
    return {name: private_prefix(agent, node) + name for name in SERVICES[node]}


def check_agents(agents):
    """Problems (texts) with a list of agent names: each must be a ROS base name, no repeats."""
    reason = checks.names(agents)
    return [] if reason is None else [reason]


def check_remap(node, remap):
    """Problems (texts) with a remap map for ``node``: keys must be names the node uses, values
    relative names (a global target would leave the agent's namespace)."""
    if remap is None:
        return []
    if not isinstance(remap, dict):
        return ['must be a map {name: new name}, got %r' % (remap,)]
    problems = []
    for key, value in remap.items():
        if key not in TOPICS[node]:
            problems.append('%r is not a topic of %s (%s)' % (key, node, ', '.join(TOPICS[node])))
        elif checks.base_name(value) is not None:
            problems.append('%s: %r is not a relative base name' % (key, value))
    return problems


def tick_groups(rates, tick):
    """The loops that tick the controllers: [(rate, [agents])].

    ``rates``: {agent: rate in Hz}, in agent order. 'shared': one loop per distinct rate (one
    when every agent has the default); 'per_agent': one loop per agent, as separate nodes have.
    """
    if tick not in TICKS:
        raise ValueError('tick must be one of %s, got %r' % (', '.join(TICKS), tick))
    if tick == 'per_agent':
        return [(rate, [agent]) for agent, rate in rates.items()]
    groups = {}
    for agent, rate in rates.items():
        groups.setdefault(rate, []).append(agent)
    return list(groups.items())
