"""Waiting on the formation node's latched ~status (FormationStatus): for tests, benchmarks,
the demo and tools, instead of polling the parameter server."""
import threading
import time

import rospy

from formation_msgs.msg import FormationStatus, ScenarioEvent

TOPIC = 'formation_stabilization/status'   # relative: resolved in the caller's namespace


class StatusWatcher:
    """Keeps the latest status and wakes waiters on every new one."""

    def __init__(self, topic=TOPIC, on_status=None):
        self.cond = threading.Condition()
        self.msg = None
        self.on_status = on_status
        self.sub = rospy.Subscriber(topic, FormationStatus, self._on_status, queue_size=10)

    def _on_status(self, msg):
        if self.on_status is not None:
            self.on_status(msg)
        with self.cond:
            self.msg = msg
            self.cond.notify_all()

    def latest(self):
        with self.cond:
            return self.msg

    def wait(self, ready=lambda st: True, wall_timeout=60.0):
        """The first status (the latest one included) for which ``ready`` holds, or None after
        ``wall_timeout`` seconds of wall time or at shutdown."""
        deadline = time.monotonic() + wall_timeout
        with self.cond:
            while self.msg is None or not ready(self.msg):
                left = deadline - time.monotonic()
                if left <= 0 or rospy.is_shutdown():
                    return None
                self.cond.wait(min(left, 1.0))   # woken by every status; the 1 s only re-checks shutdown
            return self.msg

    def close(self):
        self.sub.unregister()


def started(st):
    """The formation node has computed goals for the current formation."""
    return not st.started.is_zero()


def positions(st):
    """The active formation of a status as an n x 2 list of rows."""
    flat = list(st.positions)
    return [flat[2 * i:2 * i + 2] for i in range(len(st.agents))]


def wait_summary(wall_timeout, topic='scenario/events'):
    """Waits for the scenario's summary event (ScenarioEvent SUMMARY). Returns (summary or None
    after ``wall_timeout`` s of wall time, the last event seen or None)."""
    seen = []
    done = threading.Event()

    def on_event(msg):
        seen.append(msg)
        if msg.kind == ScenarioEvent.SUMMARY:
            done.set()
    sub = rospy.Subscriber(topic, ScenarioEvent, on_event, queue_size=50)
    try:
        done.wait(wall_timeout)
    finally:
        sub.unregister()
    summary = [e for e in seen if e.kind == ScenarioEvent.SUMMARY]
    return (summary[0] if summary else None), (seen[-1] if seen else None)


def _status(wall_timeout, topic):
    """The formation node's latched status, waited for up to ``wall_timeout`` s, or None."""
    watcher = StatusWatcher(topic)
    try:
        return watcher.wait(wall_timeout=wall_timeout)
    finally:
        watcher.close()


def configured_agents(wall_timeout=60.0, topic=TOPIC):
    """The agents a helper node (spawn_agents, safety_filter, team_poses) works for: its
    ``~agents`` when set, else those of the formation node's latched status, waited for up to
    ``wall_timeout`` seconds, so that the formation configuration is loaded into the formation
    node alone. None when neither comes."""
    if rospy.has_param('~agents'):
        return rospy.get_param('~agents')
    st = _status(wall_timeout, topic)
    return None if st is None else list(st.agents)


def configured_team(wall_timeout=60.0, topic=TOPIC):
    """(agents, workspace): configured_agents' agents and the arena the same way (``~workspace``,
    else the status's workspace, the config's). Each is None when neither comes."""
    agents = rospy.get_param('~agents') if rospy.has_param('~agents') else None
    workspace = rospy.get_param('~workspace') if rospy.has_param('~workspace') else None
    if agents is None or workspace is None:
        st = _status(wall_timeout, topic)
        if st is not None:
            agents = list(st.agents) if agents is None else agents
            workspace = (list(st.workspace) or None) if workspace is None else workspace
    return agents, workspace
