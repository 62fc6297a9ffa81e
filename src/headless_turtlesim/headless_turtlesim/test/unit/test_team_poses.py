"""The simulator's team_poses: one message at the first step at or after each multiple of the
period, every turtle's pose in it, the same steps whatever the speed (simulated time)."""
import rospy

from headless_turtlesim import team_poses
from headless_turtlesim.kinematics import DT


class FakePublisher:
    def __init__(self, *args, **kwargs):
        self.sent = []

    def publish(self, msg):
        self.sent.append(msg)


def run(monkeypatch, rate, steps, start=0.0):
    monkeypatch.setattr(team_poses.rospy, 'Publisher', FakePublisher)
    pub = team_poses.TeamPosesPublisher(rate)
    times = []
    for k in range(steps):
        now = start + k * DT
        before = len(pub.pub.sent)
        pub.step(now, rospy.Time.from_sec(now), ['turtle0', 'turtle1'], [(1.0, 2.0, 0.5, 0, 0), (3.0, 4.0, -1.0, 0, 0)])
        if len(pub.pub.sent) > before:
            times.append(round(now, 6))
    return pub.pub.sent, times


def test_one_message_per_period_at_the_first_step_past_each_multiple(monkeypatch):
    sent, times = run(monkeypatch, 20.0, 64)          # 0 .. 1.008 s in 16 ms steps
    assert times[:5] == [0.0, 0.064, 0.112, 0.16, 0.208]
    assert len(times) == 21                            # 0, 0.05, ..., 1.0
    gaps = [b - a for a, b in zip(times, times[1:])]
    assert min(gaps) >= DT - 1e-9 and max(gaps) <= 0.05 + DT + 1e-9


def test_the_message_holds_every_turtle_with_the_step_stamp(monkeypatch):
    sent, _ = run(monkeypatch, 20.0, 5)
    m = sent[-1]
    assert list(m.names) == ['turtle0', 'turtle1'] and m.header.frame_id == 'world'
    assert [(p.x, p.y, p.theta) for p in m.poses] == [(1.0, 2.0, 0.5), (3.0, 4.0, -1.0)]
    assert all(t == m.header.stamp for t in m.stamps)


def test_time_going_back_starts_afresh(monkeypatch):
    monkeypatch.setattr(team_poses.rospy, 'Publisher', FakePublisher)
    pub = team_poses.TeamPosesPublisher(20.0)
    for now in (10.0, 10.016, 0.016, 0.032):           # a reset or a restarted clock
        pub.step(now, rospy.Time.from_sec(now), ['a'], [(0, 0, 0)])
    assert len(pub.pub.sent) == 2


def test_a_late_localization_stamps_each_pose_when_it_was_taken(monkeypatch):
    # a pose stream 2 steps late (bases.PoseStream): its pose is stamped 32 ms before the step,
    # so the per-robot filters inflate it by the distance the robot could have moved since
    monkeypatch.setattr(team_poses.rospy, 'Publisher', FakePublisher)
    pub = team_poses.TeamPosesPublisher(20.0)
    now = 1.0
    pub.step(now, rospy.Time.from_sec(now), ['a', 'b'], [(0, 0, 0), (1, 1, 0)], ages=[2, 0])
    m = pub.pub.sent[-1]
    assert abs((m.header.stamp - m.stamps[0]).to_sec() - 2 * DT) < 1e-9
    assert m.stamps[1] == m.header.stamp


def test_a_pose_stream_remembers_when_its_latest_pose_was_taken():
    from headless_turtlesim import bases
    fig = dict(bases.resolve('turtlebot2'))
    s = bases.PoseStream(fig, 0, 'turtle0')
    delay = bases.steps(fig['pose_latency'])
    for k in range(1, 10):
        s.step(k, (float(k), 0.0, 0.0, 0.0, 0.0))
    assert s.last_sampled == 9 - delay
