"""Where the agents start, ROS-free: seeded random spawn poses inside turtlesim's world."""
import numpy as np

from headless_turtlesim.kinematics import WORLD


def spawn_poses(n, seed, world=WORLD, margin=1.0, min_separation=1.0, tries=10000):
    """n poses (x, y, theta) uniform in [margin, world - margin]^2 with random headings, at least
    ``min_separation`` apart where that is possible; the same seed gives the same poses."""
    rng = np.random.default_rng(seed)
    poses = []
    for _ in range(n):
        for attempt in range(tries):
            x, y = rng.uniform(margin, world - margin, 2)
            if all(np.hypot(x - px, y - py) >= min_separation for px, py, _ in poses):
                break
        poses.append((float(x), float(y), float(rng.uniform(-np.pi, np.pi))))
    return poses
