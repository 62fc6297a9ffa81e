"""The formation workspace's simulation testbed (spawner, scenario, lossy relay, models)."""
