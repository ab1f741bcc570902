# Installs the Python package in src/ through catkin (catkin_python_setup in CMakeLists.txt).
# Do not run this file yourself; `make build` does what is needed.
from catkin_pkg.python_setup import generate_distutils_setup
from setuptools import find_packages, setup

setup(**generate_distutils_setup(packages=find_packages("src"), package_dir={"": "src"}))
