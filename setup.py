# Installs the hybrid_sa Python package from src/ (called by catkin_python_setup, not by users).
from setuptools import setup
from catkin_pkg.python_setup import generate_distutils_setup

setup(**generate_distutils_setup(packages=["hybrid_sa", "hybrid_sa.ros"], package_dir={"": "src"}))
