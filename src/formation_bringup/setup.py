"""Installs the formation_bringup Python package (catkin_python_setup)."""
from catkin_pkg.python_setup import generate_distutils_setup
from setuptools import setup

setup(**generate_distutils_setup(packages=['formation_bringup'], package_dir={'': 'src'}))
