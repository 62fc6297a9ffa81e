"""Installs the rosbag_tests Python module (catkin_python_setup)."""
from catkin_pkg.python_setup import generate_distutils_setup
from setuptools import setup

setup(**generate_distutils_setup(packages=['rosbag_tests'], package_dir={'': 'src'}))
