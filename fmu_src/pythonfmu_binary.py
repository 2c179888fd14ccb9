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

#: sha256 of the one binary the work-arounds were analysed on (PythonFMU 0.7.0, linux64)
KNOWN_SHA256 = "4be156a552c16f30eb4395805c59855d8d4086056d0f165442565f6c5fbac0c9"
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


class UnknownBinary(RuntimeError):
    """PythonFMU's linux64 binary is not the build the work-arounds were made for."""


def pystate_fix(library: Path) -> dict:
    """What ``runtime/pythonfmu_fix.py`` needs for this binary.

    The work-arounds (this one and the slave's ``_outlive_release``) patch memory and
    reference counts of one specific build; they are applied only to the binary whose
    sha256 is :data:`KNOWN_SHA256`.

    Parameters
    ----------
    library : Path
        pythonfmu's ``libpythonfmu-export.so`` (x86-64 ELF).

    Returns
    -------
    dict
        ``{"offset": address of pyState relative to the load base, "sha256": ...}``.

    Raises
    ------
    UnknownBinary
        If the binary's sha256 is not the known one (another PythonFMU build), or its
        layout is not the analysed one.
    """
    data = Path(library).read_bytes()
    digest = hashlib.sha256(data).hexdigest()
    if digest != KNOWN_SHA256:
        raise UnknownBinary(
            f"{library} (sha256 {digest}) is not the PythonFMU 0.7.0 linux64 binary "
            f"(sha256 {KNOWN_SHA256}) whose defects this project works around; build "
            "with binary='native' (needs a C compiler) or install pythonfmu 0.7.0")
    symbol = _symbol(data, PYSTATE_SYMBOL)
    if symbol is None or symbol[1] != 16 or _first_load(data) != (0, 0):
        raise UnknownBinary(f"{library}: the static pyState is not where the analysis "
                            "found it")
    return {"offset": symbol[0], "sha256": digest}
