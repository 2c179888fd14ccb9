"""The FMU bundle's bytecode cache (fmu_src/runtime/bytecode.py), in-process.

A package imported from a second directory with the same sources (a host's next
extraction of the FMU) must get its code from the per-user cache, not compile it, and
behave as compiled from its own files (the code relocated to them); a damaged cache file
is compiled again; with ``sys.dont_write_bytecode`` nothing is written.
"""
import importlib
import importlib.util
import sys
from pathlib import Path

import pytest

from fmu_src.runtime import bytecode

SOURCE = '''
def outer(x):
    def inner(y):
        return y * 2.0
    return inner(x) + 1.0


class Thing:
    def where(self):
        return Thing.where.__code__.co_filename
'''


@pytest.fixture()
def cache(tmp_path, monkeypatch):
    """An empty cache directory; sys.modules and the finders restored afterwards."""
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "xdg"))
    monkeypatch.setattr(sys, "dont_write_bytecode", False)
    modules, finders = dict(sys.modules), dict(sys.path_importer_cache)
    yield tmp_path / "xdg" / "ancf_model" / "bytecode"
    for name in set(sys.modules) - set(modules):
        del sys.modules[name]
    sys.path_importer_cache.clear()
    sys.path_importer_cache.update(finders)


def _extraction(tmp_path, name):
    """``name/__init__.py`` and ``name/mod.py`` (SOURCE) in a fresh directory, imported as
    the slave imports the bundle (``spec_from_file_location``) after :func:`install`."""
    folder = tmp_path / name / name
    folder.mkdir(parents=True)
    (folder / "__init__.py").write_text("", encoding="utf-8")
    (folder / "mod.py").write_text(SOURCE, encoding="utf-8")
    assert bytecode.install(folder) == 1
    spec = importlib.util.spec_from_file_location(
        name, folder / "__init__.py", submodule_search_locations=[str(folder)])
    package = importlib.util.module_from_spec(spec)
    sys.modules[name] = package
    spec.loader.exec_module(package)
    return folder, importlib.import_module(f"{name}.mod")


def _refuse_compiling(monkeypatch):
    def refuse(self, data, path):
        raise AssertionError(f"{path} was compiled, not read from the cache")
    monkeypatch.setattr(bytecode.CachedSourceLoader, "source_to_code", refuse)


def test_a_second_extraction_reads_the_cache(tmp_path, cache, monkeypatch):
    first_dir, first = _extraction(tmp_path, "_bc_first")
    assert len(list(cache.glob("*.code"))) == 1  # mod.py (__init__ is the slave's import)
    _refuse_compiling(monkeypatch)
    second_dir, second = _extraction(tmp_path, "_bc_second")
    assert second.outer(3.0) == first.outer(3.0) == 7.0  # 3 * 2 + 1, exact in binary
    # relocated: the nested code names this extraction's file, not the first one's
    assert second.Thing().where() == str(second_dir / "mod.py")
    assert second.outer.__code__.co_consts[1].co_filename == str(second_dir / "mod.py")
    assert first.Thing().where() == str(first_dir / "mod.py")


def test_a_damaged_cache_file_is_compiled_again(tmp_path, cache):
    _extraction(tmp_path, "_bc_one")
    (damaged,) = cache.glob("*.code")
    damaged.write_bytes(b"\xff not marshal data")
    _, mod = _extraction(tmp_path, "_bc_two")
    assert mod.outer(3.0) == 7.0
    assert damaged.stat().st_size > 100  # rewritten with the compiled code


def test_dont_write_bytecode_writes_nothing(tmp_path, cache, monkeypatch):
    monkeypatch.setattr(sys, "dont_write_bytecode", True)
    _, mod = _extraction(tmp_path, "_bc_quiet")
    assert mod.outer(1.0) == 3.0
    assert not cache.exists() or not list(cache.iterdir())


def test_other_imports_are_untouched(tmp_path, cache):
    """Only the installed directories load through the cache."""
    folder, _ = _extraction(tmp_path, "_bc_scope")
    assert isinstance(sys.path_importer_cache[str(folder)].find_spec(
        "_bc_scope.mod").loader, bytecode.CachedSourceLoader)
    assert not isinstance(importlib.util.find_spec("json").loader,
                          bytecode.CachedSourceLoader)
    assert Path(sys.modules["_bc_scope.mod"].__file__) == folder / "mod.py"
