"""Facts about pythonfmu's prebuilt Linux binary that the runtime work-around needs.

pythonfmu 0.7's ``libpythonfmu-export.so`` keeps the interpreter guard in a static
``std::shared_ptr<PyState> pyState`` and also resets it from a library destructor
(``finalizePythonInterpreter``), which runs *after* the static's own destructor: at
process exit or library unload the already freed control block is decremented again -
a use after free that corrupts the heap (seen as aborts at exit, e.g. "free(): corrupted
unsorted chunks", in Python and in C hosts alike).  ``runtime/pythonfmu_fix.py`` gives the
shared pointer one extra use count so that the two releases balance; for that it needs
the address of ``pyState`` inside the library, read here from the ELF symbol table.
"""
from __future__ import annotations

import hashlib
import struct
from pathlib import Path
from typing import Optional

#: mangled name of the static ``(anonymous namespace)::pyState``
PYSTATE_SYMBOL = "_ZN12_GLOBAL__N_17pyStateE"
_PT_LOAD = 1
_SHT_SYMTAB = 2


def _sections(data: bytes) -> list:
    shoff, = struct.unpack_from("<Q", data, 0x28)
    shentsize, shnum = struct.unpack_from("<HH", data, 0x3A)
    return [struct.unpack_from("<IIQQQQIIQQ", data, shoff + i * shentsize)
            for i in range(shnum)]


def _first_load(data: bytes) -> tuple:
    phoff, = struct.unpack_from("<Q", data, 0x20)
    phentsize, phnum = struct.unpack_from("<HH", data, 0x36)
    for i in range(phnum):
        p_type, _, p_offset, p_vaddr = struct.unpack_from("<IIQQ", data,
                                                          phoff + i * phentsize)
        if p_type == _PT_LOAD:
            return p_offset, p_vaddr
    raise ValueError("no PT_LOAD segment")


def _symbol(data: bytes, name: str) -> Optional[tuple]:
    sections = _sections(data)
    for sh in sections:
        if sh[1] != _SHT_SYMTAB:
            continue
        strtab = sections[sh[6]]
        names = data[strtab[4]:strtab[4] + strtab[5]]
        for offset in range(sh[4], sh[4] + sh[5], 24):
            st_name, _, _, _, value, size = struct.unpack_from("<IBBHQQ", data, offset)
            end = names.index(b"\0", st_name)
            if names[st_name:end] == name.encode():
                return value, size
    return None


def pystate_fix(library: Path) -> Optional[dict]:
    """What ``runtime/pythonfmu_fix.py`` needs for this binary, or None if not applicable.

    Parameters
    ----------
    library : Path
        pythonfmu's ``libpythonfmu-export.so`` (x86-64 ELF).

    Returns
    -------
    dict or None
        ``{"offset": address of pyState relative to the load base, "sha256": ...}``; None
        if the file is not a little-endian ELF64 with the symbol (e.g. a fixed pythonfmu),
        or if its first segment is not mapped from offset 0 at address 0.
    """
    data = Path(library).read_bytes()
    if data[:4] != b"\x7fELF" or data[4] != 2 or data[5] != 1:
        return None
    symbol = _symbol(data, PYSTATE_SYMBOL)
    if symbol is None or symbol[1] != 16 or _first_load(data) != (0, 0):
        return None
    return {"offset": symbol[0], "sha256": hashlib.sha256(data).hexdigest()}
