"""The compiled (numba) time loop: when it runs, and what says so.

With numba installed (the extra ``fast``: ``pip install "ancf-fmu[fast]"``)
:class:`ancf_model.GeneralizedAlpha` runs its steps on the compiled loop of
:mod:`ancf_model.jit.kernels.loop`, for every model and loading it covers
(:func:`ancf_model.jit.steps.covered`); otherwise, with
``ANCF_MODEL_JIT=0`` in the environment (read when this module is
imported), or with ``jit=False``, it runs the numpy path unchanged.  The
numpy path is the reference: both give the same iteration counts and
agree to round-off (tests/test_jit.py).

Every stepper reports the path it runs, ``path`` (``"numba"`` or
``"numpy"``), and ``jit_reason``, why not the compiled one (``""`` when it
runs); :func:`ancf_model.simulate` copies both into ``stats``.

numba is imported, and the loop compiled (or loaded from numba's on-disk
cache), only when the first stepper that uses it is made, so ``import
ancf_model`` does not pay for it.  A failed compilation falls back to the
numpy path for the rest of the process, with one warning.
"""
import contextlib
import importlib
import importlib.util
import os
import sys
import warnings
from pathlib import Path

#: environment variable: ``0`` turns the compiled path off for the process
ENV = "ANCF_MODEL_JIT"
_default = [os.environ.get(ENV, "1").strip() != "0"]
_broken = []  # why the compiled loop cannot be used in this process (once it failed)
_ready = set()  # compiled functions known to be built (or loaded) in this process


class CompileWarning(RuntimeWarning):
    """The compiled loop failed to build; the process runs the numpy path."""


@contextlib.contextmanager
def enabled(flag: bool):
    """Within the block, steppers made with ``jit=None`` use (True) or not the compiled path.

    The process default comes from ``ANCF_MODEL_JIT``; tests and benchmarks use this to
    run one case on both paths in one process.
    """
    _default.append(bool(flag))
    try:
        yield
    finally:
        _default.pop()


_MARKER = Path(__file__).with_name("kernels_package.txt")
#: in an FMU, the name of the kernel package (read at import: hosts delete extractions)
_SHIPPED = _MARKER.read_text(encoding="utf-8").strip() if _MARKER.is_file() else None


def kernel_package():
    """The package of the compiled kernels (imports numba).

    ``ancf_model.jit.kernels``, or in an FMU the top-level package named in the file
    ``kernels_package.txt`` beside this module, which sits beside the bundle's package in
    the FMU's resources (named by its content, see ``fmu_src/compiled.py``); a package of
    that name imported before (by an FMU of the same kernels) is reused.
    """
    if _SHIPPED is None:
        return importlib.import_module(__name__ + ".kernels")
    if _SHIPPED not in sys.modules:  # beside the bundle's (current) directory
        bundle = sys.modules[__name__.split(".")[0]]
        folder = Path(bundle.__path__[0]).parent / _SHIPPED
        spec = importlib.util.spec_from_file_location(
            _SHIPPED, folder / "__init__.py", submodule_search_locations=[str(folder)])
        package = importlib.util.module_from_spec(spec)
        sys.modules[_SHIPPED] = package
        try:
            spec.loader.exec_module(package)
        except BaseException:
            sys.modules.pop(_SHIPPED, None)
            raise
    return sys.modules[_SHIPPED]


def preload() -> bool:
    """Import the compiled kernels now, if the compiled path can run (numba imports).

    For an FMU, whose resources directory may be gone when the first step runs.  Returns
    whether they were loaded.
    """
    if not _default[-1] or _broken or numba_version() is None:
        return False
    kernel_package()
    return True


def numba_version():
    """The installed numba's version string, or None when numba does not import."""
    try:
        import numba
    except ImportError:
        return None
    return numba.__version__


def select(stepper, jit=None) -> tuple:
    """``(driver or None, path, reason)`` for a stepper (see the module docstring).

    ``jit``: None for the process default, True or False to ask for a path.
    """
    if jit is not None and not isinstance(jit, bool):
        raise ValueError(f"jit must be None, True or False, got {jit!r}")
    wanted = _default[-1] if jit is None else jit
    if not wanted:
        return None, "numpy", ("jit=False" if jit is False else f"{ENV}=0")
    if _broken:
        return None, "numpy", _broken[0]
    if numba_version() is None:
        return None, "numpy", "numba is not installed (pip install ancf-fmu[fast])"
    from . import steps
    reason = steps.covered(stepper.model, stepper.loading)
    if reason:
        return None, "numpy", reason
    return steps.CompiledSteps(stepper), "numba", ""


class CompileFailed(Exception):
    """The compiled loop could not be built (raised once per process at most)."""


def call(function, args, key=""):
    """``function(*args)``; on the first call in a process with ``key`` (the kind of
    model: its arguments' types), compile it for these arguments explicitly first.

    Raises :class:`CompileFailed` (and records why, so that every later stepper runs
    the numpy path) when the compilation or the cache load fails.
    """
    if (function, key) in _ready:
        return function(*args)
    try:
        import numba
        function.compile(tuple(numba.typeof(a) for a in args))
    except Exception as err:  # noqa: BLE001 - any failure to build: numpy from now on
        _broken.append(f"compilation failed ({type(err).__name__}: {err})")
        warnings.warn(f"ancf_model: the compiled time loop failed to build, the "
                      f"process runs the numpy path: {_broken[0]}", CompileWarning,
                      stacklevel=4)
        raise CompileFailed(_broken[0]) from None
    _ready.add((function, key))
    return function(*args)
