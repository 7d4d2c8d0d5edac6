"""Build of the compiled step loops (prescribed motion, free base); everything else is in pyproject.toml."""
from Cython.Build import cythonize
from setuptools import Extension, setup

KERNELS = ("_coupled_kernel", "_prescribed_kernel")
setup(ext_modules=cythonize([Extension(f"flexbeam.{k}", [f"src/flexbeam/{k}.pyx"]) for k in KERNELS]))
