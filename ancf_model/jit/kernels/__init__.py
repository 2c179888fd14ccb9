"""The compiled kernels and step loop (numba), a self-contained package.

Only numpy, numba and relative imports among these modules: an FMU ships a
copy as a top-level package named by the content of these files
(``fmu_src/compiled.py``), so that numba's cache, which records each
function's module name, serves every FMU built from the same sources.
:func:`ancf_model.jit.kernel_package` finds the package in use.
"""
from . import beams, loop, parts, tangent

__all__ = ["beams", "loop", "parts", "tangent"]
