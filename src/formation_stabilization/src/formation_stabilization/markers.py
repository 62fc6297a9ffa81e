"""What rviz shows of a formation, ROS-free: marker geometry from plain arrays.

The formation_markers node (markers_node) turns the shapes built here into
visualization_msgs/Marker messages one for one: a Shape's ``kind`` is a Marker type, its
``(ns, id)`` the marker's stable key. Namespaces (ids in brackets):

    walls      the world's four walls, one closed line strip [0]
    formation  the outline of the target formation, slots joined in agent order [0]
    slots      agent i's slot in the rotated formation where it would settle, a disc [i]
    goals      agent i's latest goal, a sphere [i]
    edges      the sensing graph between the agents' positions [i * n + j]: an arrow i -> j
               where only agent i senses j (a_ij > 0, a_ji = 0), a line where both sense each
               other (one per pair, i < j)
    safety     agent i's safety circle, radius safety_distance / 2 [i] (when a radius is given)
    robots     agent i's heading, an arrow from its position [i]
    names      agent i's name, above it [i]

"Where it would settle": the formation Z* rotated by theta and centred on the current centroid
of the present agents' positions, slot_i = mean(p) + R (z_i - mean(z)). On a weight-balanced
graph (the report's complete graph) equation (1) keeps the centroid of the positions, so this is
exactly where the formation settles; on an unbalanced graph it drifts (eight.yaml settles around
its anchors) and these slots are the least-squares fit of the shape to where the agents are now,
the same fit the shape error measures.

An agent that is not present (no fresh pose) has none of its markers: no slot, goal, safety
circle, robot, name, nor any edge to or from it; Tracker says which keys to delete.
"""
import math
from dataclasses import dataclass, field

import numpy as np

# Marker types used (visualization_msgs/Marker constants of the same names).
ARROW, CYLINDER, SPHERE, LINE_STRIP, TEXT = 'arrow', 'cylinder', 'sphere', 'line_strip', 'text'

ROBOT_RADIUS = 0.2      # m: edges start and end this far from a centre (a turtle's half-size)
SLOT_RADIUS = 0.25      # m: the slot discs
GOAL_DIAMETER = 0.18    # m
LINE_WIDTH = 0.04       # m: walls, outline, graph lines
NAME_HEIGHT = 0.35      # m: text height of the names

WALL_COLOR = (0.85, 0.85, 0.85, 1.0)
OUTLINE_COLOR = (1.0, 1.0, 1.0, 0.6)
EDGE_COLOR = (1.0, 0.8, 0.2, 0.8)
# One colour per agent (cycled): its slot, goal, safety circle, robot and name share it.
PALETTE = [(0.90, 0.30, 0.25), (0.25, 0.65, 0.95), (0.35, 0.80, 0.35), (0.95, 0.60, 0.15),
           (0.75, 0.45, 0.90), (0.20, 0.85, 0.80), (0.95, 0.45, 0.70), (0.70, 0.70, 0.30)]

NAMESPACES = ('walls', 'formation', 'slots', 'goals', 'edges', 'safety', 'robots', 'names')


@dataclass
class Shape:
    """One marker: ``points`` for lines and arrows between points, else ``position`` and
    ``yaw``; ``scale`` as a Marker's (x, y, z); ``color`` (r, g, b, a) in [0, 1]."""
    ns: str
    id: int
    kind: str
    scale: tuple
    color: tuple
    points: list = field(default_factory=list)
    position: tuple = (0.0, 0.0, 0.0)
    yaw: float = 0.0
    text: str = ''

    @property
    def key(self):
        return (self.ns, self.id)


def agent_color(i, alpha=1.0):
    return PALETTE[i % len(PALETTE)] + (alpha,)


def settled_slots(positions, z, theta, present=None):
    """n x 2 slots of the formation ``z`` rotated by ``theta`` and centred on the centroid of the
    present agents' positions (see the module docstring); NaN rows for absent agents, all NaN
    when no agent is present."""
    p = np.asarray(positions, dtype=float)
    z = np.asarray(z, dtype=float)
    n = z.shape[0]
    mask = np.ones(n, dtype=bool) if present is None else np.asarray(present, dtype=bool)
    out = np.full((n, 2), np.nan)
    if not mask.any():
        return out
    c, s = math.cos(theta), math.sin(theta)
    rz = z @ np.array([[c, -s], [s, c]]).T
    out[mask] = p[mask].mean(axis=0) + rz[mask] - rz[mask].mean(axis=0)
    return out


def graph_edges(adjacency):
    """[(i, j, directed)] of the sensing graph, i -> j where a_ij > 0: a pair that senses both
    ways once, as (min, max, False); a one-way edge as (i, j, True)."""
    a = np.asarray(adjacency.toarray() if hasattr(adjacency, 'toarray') else adjacency, dtype=float) > 0
    out = []
    for i, j in zip(*np.nonzero(a)):
        i, j = int(i), int(j)
        if a[j, i]:
            if i < j:
                out.append((i, j, False))
        else:
            out.append((i, j, True))
    return out


def _shortened(p, q, by):
    """The segment p -> q with ``by`` taken off both ends (None when nothing would be left)."""
    d = np.asarray(q, dtype=float) - np.asarray(p, dtype=float)
    length = float(np.hypot(*d))
    if length <= 2.0 * by:
        return None
    u = d / length
    return tuple(np.asarray(p) + by * u), tuple(np.asarray(q) - by * u)


def wall_shape(workspace):
    xmin, ymin, xmax, ymax = (float(v) for v in workspace)
    corners = [(xmin, ymin), (xmax, ymin), (xmax, ymax), (xmin, ymax), (xmin, ymin)]
    return Shape('walls', 0, LINE_STRIP, (LINE_WIDTH, 0.0, 0.0), WALL_COLOR,
                 points=[(x, y, 0.0) for x, y in corners])


def build(agents, poses, present, z, theta, goals, edges, workspace, safety_radius=0.0):
    """Every shape for the current state.

    ``poses`` n x 3 (x, y, yaw) of the agents, ``present`` n booleans (a fresh pose), ``z`` the
    n x 2 formation, ``theta`` its rotation, ``goals`` n x 2 (NaN rows: no fresh goal), ``edges``
    from graph_edges, ``workspace`` (xmin, ymin, xmax, ymax) or None, ``safety_radius`` m
    (0: no safety circles).
    """
    poses = np.asarray(poses, dtype=float)
    goals = np.asarray(goals, dtype=float)
    present = np.asarray(present, dtype=bool)
    n = len(agents)
    shapes = [] if workspace is None else [wall_shape(workspace)]
    slots = settled_slots(poses[:, :2], z, theta, present)
    idx = np.flatnonzero(present)
    if idx.size >= 2:
        ring = [(float(slots[i, 0]), float(slots[i, 1]), 0.0) for i in idx]
        shapes.append(Shape('formation', 0, LINE_STRIP, (LINE_WIDTH, 0.0, 0.0), OUTLINE_COLOR,
                            points=ring + ring[:1]))
    for i in idx:
        x, y, yaw = (float(v) for v in poses[i])
        sx, sy = float(slots[i, 0]), float(slots[i, 1])
        shapes.append(Shape('slots', i, CYLINDER, (2 * SLOT_RADIUS, 2 * SLOT_RADIUS, 0.02),
                            agent_color(i, 0.55), position=(sx, sy, 0.01)))
        if np.isfinite(goals[i]).all():
            shapes.append(Shape('goals', i, SPHERE, (GOAL_DIAMETER,) * 3, agent_color(i),
                                position=(float(goals[i, 0]), float(goals[i, 1]), 0.05)))
        if safety_radius > 0:
            shapes.append(Shape('safety', i, CYLINDER, (2 * safety_radius, 2 * safety_radius, 0.01),
                                agent_color(i, 0.25), position=(x, y, 0.005)))
        shapes.append(Shape('robots', i, ARROW, (0.45, 0.1, 0.1), agent_color(i),
                            position=(x, y, 0.03), yaw=yaw))
        shapes.append(Shape('names', i, TEXT, (0.0, 0.0, NAME_HEIGHT), agent_color(i),
                            position=(x, y + 0.45, 0.3), text=agents[i]))
    for i, j, directed in edges:
        if not (present[i] and present[j]):
            continue
        seg = _shortened(poses[i, :2], poses[j, :2], ROBOT_RADIUS)
        if seg is None:
            continue
        (ax, ay), (bx, by) = seg
        pts = [(float(ax), float(ay), 0.02), (float(bx), float(by), 0.02)]
        if directed:   # shaft diameter, head diameter, head length
            shapes.append(Shape('edges', i * n + j, ARROW, (0.04, 0.14, 0.22), EDGE_COLOR, points=pts))
        else:
            shapes.append(Shape('edges', i * n + j, LINE_STRIP, (LINE_WIDTH, 0.0, 0.0), EDGE_COLOR,
                                points=pts))
    return shapes


class Tracker:
    """Remembers the keys published last time: ``update`` returns the keys to delete now."""

    def __init__(self):
        self.keys = set()

    def update(self, shapes):
        now = {s.key for s in shapes}
        gone = sorted(self.keys - now)
        self.keys = now
        return gone

    def clear(self):
        """Every key published, to delete at shutdown; forgets them."""
        gone, self.keys = sorted(self.keys), set()
        return gone
