"""Work-around for a use after free in pythonfmu 0.7's Linux binary (see
``fmu_src/pythonfmu_binary.py`` for the analysis).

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
import os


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
