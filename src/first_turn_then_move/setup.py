"""Installs the first_turn_then_move Python package (catkin_python_setup)."""
from setuptools import setup
from catkin_pkg.python_setup import generate_distutils_setup

setup(**generate_distutils_setup(packages=['first_turn_then_move'], package_dir={'': 'src'}))
