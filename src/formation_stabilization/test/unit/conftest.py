"""Lets the unit tests import the shared bad-configuration cases from test/."""
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), '..'))
