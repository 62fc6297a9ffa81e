"""pytest settings for every unit test of the workspace (`make unit` runs pytest from here).

Hypothesis' default deadline (200 ms per example) measures how busy the machine is, not the
code: beside a rostest suite on two cores one example took 304 ms once and 51 ms when re-run,
and the test failed as "Flaky". The examples still run, and their assertions still hold, with
no deadline."""
from hypothesis import settings

settings.register_profile('workspace', deadline=None)
settings.load_profile('workspace')
