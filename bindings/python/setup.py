# cffi builds its extension through setuptools' `cffi_modules`; everything else is in pyproject.toml.
from setuptools import setup

setup(cffi_modules=["lightgraph_build.py:ffibuilder"])
