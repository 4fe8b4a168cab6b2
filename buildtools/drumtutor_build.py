"""The wheel's build backend: setuptools', asking for numba and numpy as well when a wheel
(not an editable install) is built, so that setup.py can compile the live mixer, the sixel
encoder and the IK ahead of time into the wheel (drumtutor/core/compiled/aot.py). An installed drumtutor then
runs them without numba, as a ``make setup`` checkout does; the editable install of ``make
setup`` gets its module from scripts/precompile.py instead and needs no more than
setuptools to build."""
from setuptools import build_meta as _setuptools
from setuptools.build_meta import *  # the rest of the PEP 517 hooks as they are

AHEAD_OF_TIME = ["numba>=0.59", "numpy>=1.26"]


def get_requires_for_build_wheel(config_settings=None):
    return _setuptools.get_requires_for_build_wheel(config_settings) + AHEAD_OF_TIME
