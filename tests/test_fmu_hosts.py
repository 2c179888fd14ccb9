"""The native binary in C hosts that have no Python of their own (Linux, a C compiler).

The binary then loads the libpython it was built with and starts the interpreter: these
tests check that start-up is safe when several copies of the binary race to do it, and
that every way it can fail ends in fmi2Instantiate returning NULL with a message, never
in the host process dying (``Py_InitializeEx`` itself exits on a bad home).
"""
import os
import shutil
import subprocess
import sys
import sysconfig
from pathlib import Path

import pytest

from fmu_helpers import REPO, TESTS, fmu2d, fmu3d  # noqa: F401

pytestmark = pytest.mark.skipif(
    not sys.platform.startswith("linux") or shutil.which("cc") is None,
    reason="needs Linux and a C compiler")


def _compile(source: Path, target: Path) -> Path:
    import fmpy

    headers = Path(fmpy.__file__).parent / "c-code"
    subprocess.run(["cc", "-O1", "-pthread", f"-I{headers}", "-o", str(target),
                    str(source), "-ldl"], check=True, timeout=120)
    return target


def _env(**extra) -> dict:
    """A C host's environment: no Python variables but PYTHONPATH (numpy, scipy)."""
    env = {"PATH": os.environ.get("PATH", ""),
           "PYTHONPATH": sysconfig.get_paths()["purelib"]}
    env.update(extra)
    return env


def test_copies_of_the_binary_start_python_concurrently(fmu2d, fmu3d, tmp_path):
    """Two threads, each with its own extraction (its own copy of the binary), start
    together: without a lock shared by the copies both started the interpreter and the
    host died (SIGSEGV or "Fatal Python error") in 10 of 10 runs."""
    host = _compile(TESTS / "hosts" / "threaded_host.c", tmp_path / "threaded_host")
    dirs = []
    for k, fmu in enumerate((fmu2d, fmu2d, fmu2d)):
        dirs.append(tmp_path / f"x{k}")
        shutil.unpack_archive(fmu, dirs[-1], "zip")
    for trial in range(3):  # the race is not deterministic: three fresh processes
        run = subprocess.run([str(host), "AncfBeam2D", "5", *map(str, dirs)],
                             env=_env(), capture_output=True, text=True, timeout=300)
        assert run.returncode == 0, run.stdout + run.stderr
        values = [line.split()[2] for line in run.stdout.splitlines()
                  if line.startswith("ok ")]
        assert len(values) == 3 and len(set(values)) == 1  # same FMU, same numbers


@pytest.fixture(scope="module")
def c_host(fmu2d, tmp_path_factory):
    """The example C host and an extraction of the default FMU."""
    tmp = tmp_path_factory.mktemp("c_host")
    host = _compile(REPO / "fmu_src" / "examples" / "c_host.c", tmp / "c_host")
    shutil.unpack_archive(fmu2d, tmp / "fmu", "zip")
    return host, tmp / "fmu"


def _run(c_host, env):
    host, unzipped = c_host
    return subprocess.run([str(host), str(unzipped), "AncfBeam2D", "2", "0.001", "0"],
                          env=env, capture_output=True, text=True, timeout=300)


def test_a_wrong_python_home_is_a_refused_instantiation(c_host):
    run = _run(c_host, _env(PYTHONHOME="/nonexistent"))
    assert run.returncode == 4  # c_host: "fmi2Instantiate failed", not a dead process
    assert "has no standard library" in run.stdout and "PYTHONHOME" in run.stdout


def test_a_missing_libpython_is_a_refused_instantiation(c_host):
    run = _run(c_host, _env(ANCF_FMU_LIBPYTHON="/nonexistent/libpython3.so"))
    assert run.returncode == 4
    assert "libpython could not be loaded" in run.stdout


def test_missing_numpy_is_refused_at_instantiation(c_host, tmp_path):
    fake = tmp_path / "numpy"
    fake.mkdir()
    (fake / "__init__.py").write_text("raise ImportError('numpy is not installed')\n")
    env = _env()
    env["PYTHONPATH"] = f"{tmp_path}{os.pathsep}{env['PYTHONPATH']}"
    run = _run(c_host, env)
    assert run.returncode == 4
    assert "numpy is not installed" in run.stdout
