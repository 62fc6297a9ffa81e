"""Reading a recorded series bag: poses, goals grouped by update, and the scenario's events.

Needs Debian's rosbag Python module, not a ROS master.
"""
from collections import defaultdict

import numpy as np
import rosbag
import yaml


EVENTS_TOPIC = '/scenario/events'
KIND_NAMES = {0: 'start', 1: 'done', 2: 'summary'}   # formation_msgs/ScenarioEvent


def event_dict(msg):
    """A recorded formation_msgs/ScenarioEvent as the dict the checks read: series,
    step, kind ('start', 'done', 'summary'), what, t (its stamp), ok, duration, agent, detail,
    and action {'service', 'request'} when the step called a service."""
    ev = dict(series=msg.series, step=msg.step, kind=KIND_NAMES.get(msg.kind, str(msg.kind)), what=msg.what,
              t=msg.header.stamp.to_sec(), ok=msg.ok, duration=msg.duration, agent=msg.agent, detail=msg.detail)
    if msg.service:
        ev['action'] = dict(service=msg.service, request=yaml.safe_load(msg.request) if msg.request else {})
    return ev


def load_params(bag_path):
    """The formation node's parameters of the recording (written beside the bag)."""
    with open(bag_path + '.yaml') as f:
        return yaml.safe_load(f)


class SeriesBag:
    """Everything a check needs from one bag, read once."""

    def __init__(self, path):
        self.path = path
        self.params = load_params(path)
        self.agents = list(self.params['agents'])
        index = {a: i for i, a in enumerate(self.agents)}
        self.poses = defaultdict(list)        # agent -> [(t, x, y, theta)] from the simulator
        self.robot_poses = defaultdict(list)  # agent -> [(stamp, x, y)]
        goals = defaultdict(dict)             # stamp (ns) -> {agent index: (x, y)}
        self.events = []
        with rosbag.Bag(path) as bag:
            for topic, msg, t in bag.read_messages():
                parts = topic.strip('/').split('/')
                if topic == EVENTS_TOPIC:
                    self.events.append(event_dict(msg))
                elif len(parts) == 2 and parts[0] in index:
                    agent, kind = parts
                    if kind == 'pose':
                        self.poses[agent].append((t.to_sec(), msg.x, msg.y, msg.theta))
                    elif kind == 'robot_pose':
                        self.robot_poses[agent].append((msg.header.stamp.to_sec(), msg.pose.position.x,
                                                        msg.pose.position.y))
                    elif kind == 'goal':
                        goals[msg.header.stamp.to_nsec()][index[agent]] = (msg.pose.position.x, msg.pose.position.y)
        n = len(self.agents)
        self.goal_ticks = [(ns * 1e-9, np.array([g[i] for i in range(n)]))
                           for ns, g in sorted(goals.items()) if len(g) == n]

    def positions_at(self, t):
        """Every agent's simulated position at time t (the last pose at or before t)."""
        out = []
        for a in self.agents:
            rows = self.poses[a]
            k = max(0, np.searchsorted([r[0] for r in rows], t, side='right') - 1)
            out.append(rows[k][1:3])
        return np.array(out)

    def final_positions(self):
        return np.array([self.poses[a][-1][1:3] for a in self.agents])

    def summary(self):
        s = [e for e in self.events if e.get('kind') == 'summary']
        return s[-1] if s else None

    def done(self):
        return [e for e in self.events if e.get('kind') == 'done']
