"""Installs the formation_safety Python package (catkin_python_setup)."""
from catkin_pkg.python_setup import generate_distutils_setup
from setuptools import setup

setup(**generate_distutils_setup(packages=['formation_safety'], package_dir={'': 'src'}))
