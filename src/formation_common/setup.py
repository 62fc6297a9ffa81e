"""Installs the formation_common Python package (catkin_python_setup)."""
from setuptools import setup
from catkin_pkg.python_setup import generate_distutils_setup

setup(**generate_distutils_setup(packages=['formation_common'], package_dir={'': 'src'}))
