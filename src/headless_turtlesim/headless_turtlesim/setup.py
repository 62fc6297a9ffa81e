"""Installs the headless_turtlesim Python module (catkin calls this through catkin_python_setup)."""
from catkin_pkg.python_setup import generate_distutils_setup
from setuptools import setup

setup(**generate_distutils_setup(packages=['headless_turtlesim'], package_dir={'': 'src'}))
