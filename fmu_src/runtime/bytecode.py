"""The bundled code's bytecode, cached per user (hosts extract an FMU per simulation).

Python caches a module's bytecode in ``__pycache__`` beside its source, but an FMU is
usually extracted into a new directory for every simulation (fmpy's ``simulate_fmu``
does), so its ~70 bundled modules were compiled from source at every instantiation
(about 0.3 s of a cold start on the development machine, more under load), and the FMU
ships no ``__pycache__`` (which would hold one Python version's files).  :func:`install`
makes the bundle's directories load through :class:`CachedSourceLoader`, which keeps each
module's code object in one directory per user,

    ``$XDG_CACHE_HOME`` (default ``~/.cache``) ``/ancf_model/bytecode/``,

named by the sha256 of the interpreter's bytecode magic number and the source: a file is
only ever read for the very source and Python it was made from, so it cannot be stale,
and FMUs with the same sources share it.  The code is relocated to the source being
imported (tracebacks, ``inspect`` and numba's cache see this extraction's files).  Nothing
is written with ``sys.dont_write_bytecode`` (as for ``__pycache__``); an unreadable or
unwritable cache, or a damaged file, only means compiling from source as before.  No
physics here: import plumbing of the FMU.
"""
from __future__ import annotations

import hashlib
import importlib.machinery
import importlib.util
import marshal
import os
import sys
import tempfile
import types
from pathlib import Path


def directory() -> Path:
    """The per-user bytecode cache directory (see the module docstring)."""
    root = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(root) / "ancf_model" / "bytecode"


def _relocated(code: types.CodeType, filename: str) -> types.CodeType:
    """``code`` and the code objects it holds, with ``co_filename`` = ``filename``."""
    consts = tuple(_relocated(c, filename) if isinstance(c, types.CodeType) else c
                   for c in code.co_consts)
    return code.replace(co_filename=filename, co_consts=consts)


def _store(path: Path, data: bytes) -> None:
    """Write ``data`` to ``path`` atomically (a concurrent reader never sees a part)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=".part-")
    try:
        with os.fdopen(fd, "wb") as stream:
            stream.write(data)
        os.replace(tmp, path)
    except BaseException:
        os.unlink(tmp)
        raise


class CachedSourceLoader(importlib.machinery.SourceFileLoader):
    """A source loader whose code objects come from the per-user cache when present."""

    def get_code(self, fullname):
        source = self.get_data(self.path)
        key = hashlib.sha256(importlib.util.MAGIC_NUMBER + b"\0" + source).hexdigest()
        try:
            cached = directory() / f"{key}.code"
        except RuntimeError:  # no home directory: no cache
            return self.source_to_code(source, self.path)
        try:
            code = marshal.loads(cached.read_bytes())
        except (OSError, EOFError, ValueError, TypeError):  # absent or damaged
            code = None
        if isinstance(code, types.CodeType):
            return _relocated(code, self.path)
        code = self.source_to_code(source, self.path)
        if not sys.dont_write_bytecode:
            try:
                _store(cached, marshal.dumps(code))
            except OSError:  # a read-only home: compiled again next time
                pass
        return code


def install(root: Path) -> int:
    """Load the modules of every package directory below ``root`` (``root`` included)
    through :class:`CachedSourceLoader`; returns how many directories.

    Only the finders of these directories change (``sys.path_importer_cache``), so no
    other import of the process is affected.
    """
    folders = [root, *(p for p in root.rglob("*") if p.is_dir() and p.name != "__pycache__")]
    details = (CachedSourceLoader, importlib.machinery.SOURCE_SUFFIXES)
    for folder in folders:
        sys.path_importer_cache[str(folder)] = importlib.machinery.FileFinder(
            str(folder), details)
    return len(folders)
