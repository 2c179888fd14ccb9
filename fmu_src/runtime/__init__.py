"""Runtime of the ANCF beam FMU.

``build_fmu.py`` copies this package into the FMU's resources under a build-unique name
(``_ancf_fmu_<digest>``) together with the ``ancf_model`` library as its subpackage, so
that two different FMUs in one Python process never share (or shadow) each other's code.

Modules: :mod:`.layout` (flat input/output vectors), :mod:`.models` (the model builders
a build configuration can name), :mod:`.beam` (FMI parameters -> library calls),
:mod:`.states` (the FMU state of an instance, in one object), :mod:`.codec` (FMU state
snapshots and their JSON byte form).
"""

if __name__.startswith("_ancf_fmu_"):  # in an FMU: the bundle's bytecode, cached per user
    from pathlib import Path as _Path

    from . import bytecode as _bytecode
    _HERE = _Path(__file__).parent  # as in __path__ (the finders are keyed by that text)
    for _root in (_HERE, *_HERE.parent.glob("_ancf_jit_*")):  # and the kernel package
        _bytecode.install(_root)
