"""Build of the compiled generalized-alpha step loop; everything else is in pyproject.toml."""
from Cython.Build import cythonize
from setuptools import Extension, setup

setup(ext_modules=cythonize([Extension("flexbeam._alpha_kernel", ["src/flexbeam/_alpha_kernel.pyx"])]))
