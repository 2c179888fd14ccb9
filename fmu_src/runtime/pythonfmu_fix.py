"""Work-arounds for PythonFMU 0.7's binary (the fallback where the native binary cannot be
built; see ``fmu_src/pythonfmu_binary.py`` for the analysis).

:func:`apply` runs once per instance on Linux; :func:`outlive_release` before every
exception that reaches the binary.  Both touch only the one build of the binary whose
sha256 the FMU's configuration records.

The use after free at unload:

The binary holds its interpreter guard in a static ``std::shared_ptr`` that is released
twice when the library is unloaded or the process exits: once by its static destructor and
once more by a library destructor.  :func:`balance_pystate` raises the shared pointer's use
count from 1 to 2 once per loaded copy of the library, so the second release is the one
that frees it.  Only standard-library code; it touches memory only after checking that the
object looks exactly as expected (libstdc++ ``_Sp_counted_base``: use count at +8, weak
count at +12; a live ``make_shared`` block has weak count 1).
"""
from __future__ import annotations

import ctypes
import hashlib
import os
import sys
from pathlib import Path


def _load_base(library: str):
    """Address where ``library`` is mapped from file offset 0, or None."""
    real = os.path.realpath(library)
    try:
        with open("/proc/self/maps", encoding="utf-8", errors="replace") as maps:
            for line in maps:
                fields = line.split(None, 5)
                if (len(fields) == 6 and fields[5].rstrip("\n") == real
                        and int(fields[2], 16) == 0):
                    return int(fields[0].split("-")[0], 16)
    except OSError:
        return None
    return None


def balance_pystate(library: str, offset: int) -> str:
    """Give pythonfmu's static ``pyState`` one extra use count (idempotent).

    Parameters
    ----------
    library : str
        Path of the FMU's loaded binary (``binaries/linux64/<id>.so``).
    offset : int
        Address of ``pyState`` relative to the library's load base.

    Returns
    -------
    str
        ``"fixed"``, ``"already fixed"`` or why nothing was done.
    """
    base = _load_base(library)
    if base is None:
        return "library not loaded in this process"
    address = base + offset
    pointer = ctypes.c_void_p.from_address(address).value
    block = ctypes.c_void_p.from_address(address + 8).value
    if not pointer or not block:
        return "no interpreter guard allocated"
    use = ctypes.c_int32.from_address(block + 8)
    weak = ctypes.c_int32.from_address(block + 12)
    if weak.value != 1 or use.value not in (1, 2):
        return f"unexpected reference counts (use {use.value}, weak {weak.value})"
    if use.value == 2:
        return "already fixed"
    use.value = 2
    return "fixed"


def apply(resources: str, config: dict) -> str:
    """Pin the loaded binary and balance its ``pyState`` (Linux; else nothing).

    * The binary's interpreter-guard thread may still be running the library's code when
      a host unloads the library right after a short-lived instance (seen as a segfault
      in that thread after a refused initialization, under load): the library is marked
      ``RTLD_NODELETE``, so it stays mapped until exit.
    * At exit it releases a static ``shared_ptr`` twice (:func:`balance_pystate`).

    Parameters
    ----------
    resources : str
        The instance's resources directory.
    config : dict
        The FMU's configuration (``pystate_fix``: offset and sha256 of the binary).

    Returns
    -------
    str
        What was done, for diagnostics.
    """
    fix = config.get("pystate_fix")
    library = (Path(resources).parent / "binaries" / "linux64"
               / f"{config['model_identifier']}.so")
    if fix is None or not sys.platform.startswith("linux") or not library.is_file():
        return "not applicable"
    if hashlib.sha256(library.read_bytes()).hexdigest() != fix["sha256"]:
        return "the binary is not the one the build analysed: not patched"
    try:  # pin the already loaded library (RTLD_NOLOAD: never loads a new copy)
        ctypes.CDLL(str(library), mode=os.RTLD_NOW | os.RTLD_NOLOAD | os.RTLD_NODELETE)
    except OSError:
        pass  # not loaded under this path: nothing to pin
    return balance_pystate(str(library), fix["offset"])


def outlive_release(slave) -> None:
    """Survive PythonFMU's handling of the exception about to propagate.

    On a Python exception the binary releases its references to the instance, its log
    queue and the class, and releases them again in fmi2FreeInstance (and the first two
    in fmi2Reset): without one extra reference per extra release the host crashes.  The
    leak (this instance) happens only after an fmi2Fatal.
    """
    try:
        incref = ctypes.pythonapi.Py_IncRef
    except AttributeError:  # libpython not visible to ctypes: nothing we can do
        return
    for obj, extra in ((slave, 2), (slave.log_queue, 2), (type(slave), 1)):
        for _ in range(extra):
            incref(ctypes.py_object(obj))
