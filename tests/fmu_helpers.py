"""Shared helpers of the FMU tests (``tests/test_fmu*.py``).

Two halves:

* in the test process: session-wide FMU builds (:func:`built_fmu` and the fixtures below,
  cached in this module so every test module shares one build per configuration) and
  :func:`run_isolated`, which runs a script in a fresh interpreter outside the repository;
* inside those scripts (this file is importable there, it needs only fmpy): :class:`Fmu`,
  a small fmpy-based master that records the FMU's log messages and statuses, and
  :func:`block_repository_imports`, which makes ``ancf_model`` un-importable except from
  the FMU's resources.

Fixtures are imported explicitly by the test modules (not from ``conftest.py``).
"""
from __future__ import annotations

import importlib.abc
import json
import os
import shutil
import subprocess
import sys
import tempfile
import textwrap
import threading
from pathlib import Path

TESTS = Path(__file__).resolve().parent
REPO = TESTS.parent
#: marker of the result line a subprocess prints
RESULT = "@@FMU-TEST-RESULT@@"
_BUILT: dict = {}

if "pytest" in sys.modules:  # the test process: fixtures (the project is installed)
    import pytest
else:  # a subprocess of run_isolated: only the master below is needed
    pytest = None


# ------------------------------------------------------------------ test process side
def built_fmu(tmp_path_factory, element: str = "beam2d", n_elements: int = 8,
              binary: str = "native", root: str = "support") -> Path:
    """Build (once per session) and return the FMU for this configuration."""
    key = (element, n_elements, binary, root)
    if key not in _BUILT:
        import build_fmu

        out = tmp_path_factory.mktemp(f"fmu_{element}_{n_elements}_{binary}_{root}")
        _BUILT[key] = build_fmu.build(element, n_elements, out, binary=binary, root=root)
    return _BUILT[key]


def built_plate(tmp_path_factory, element: str, nx: int, ny: int) -> Path:
    """Build (once per session) and return the plate FMU of ``nx x ny`` cells."""
    key = (element, nx, ny)
    if key not in _BUILT:
        import build_fmu

        out = tmp_path_factory.mktemp(f"fmu_{element}_{nx}x{ny}")
        _BUILT[key] = build_fmu.build(element, output=out, binary="native", nx=nx, ny=ny)
    return _BUILT[key]


def built_companion(tmp_path_factory, name: str) -> Path:
    """Build (once per session) and return the companion FMU ``name``."""
    if name not in _BUILT:
        import build_fmu

        _BUILT[name] = build_fmu.build_companion(name, tmp_path_factory.mktemp(name),
                                                 binary="native")
    return _BUILT[name]


def cosim_cart_run(tmp_path_factory, stop_time: float = 0.1, n_elements: int = 2) -> tuple:
    """Run (once per session) ``ancf examples cosim_cart`` and return its outcome.

    The gallery's cart + carried beam co-simulation, shortened (the default is 2 s and 8
    elements), run through the command line in a fresh interpreter from an empty folder.
    Returns ``(output, result, stdout, cwd)``: the ``--output`` folder, its
    ``cart_beam.json``, what the example printed and the (still empty) working folder.
    """
    key = ("cosim_cart", stop_time, n_elements)
    if key not in _BUILT:
        out = tmp_path_factory.mktemp("cosim_cart")
        cwd = tmp_path_factory.mktemp("cosim_cart_cwd")
        env = dict(os.environ, PYTHONPATH=os.pathsep.join(
            filter(None, (str(REPO), os.environ.get("PYTHONPATH")))))
        proc = subprocess.run([sys.executable, "-m", "fmu_src.cli", "examples", "cosim_cart",
                               "--output", str(out), "--stop-time", str(stop_time),
                               "--elements", str(n_elements)],
                              capture_output=True, text=True, timeout=900, cwd=cwd, env=env)
        assert proc.returncode == 0, proc.stdout + proc.stderr
        result = json.loads((out / "cart_beam.json").read_text(encoding="utf-8"))
        _BUILT[key] = (out, result, proc.stdout, cwd)
    return _BUILT[key]


if pytest is not None:
    @pytest.fixture(scope="session")
    def fmu2d(tmp_path_factory):
        """The default FMU: beam2d, 8 elements."""
        return built_fmu(tmp_path_factory, "beam2d", 8)

    @pytest.fixture(scope="session")
    def fmu2d_16(tmp_path_factory):
        """beam2d, 16 elements (a second, different FMU)."""
        return built_fmu(tmp_path_factory, "beam2d", 16)

    @pytest.fixture(scope="session")
    def fmu2d_pythonfmu(tmp_path_factory):
        """The default FMU with PythonFMU 0.7's linux64 binary (the fallback)."""
        return built_fmu(tmp_path_factory, "beam2d", 8, "pythonfmu")

    @pytest.fixture(scope="session")
    def fmu3d(tmp_path_factory):
        """beam3d, 4 elements."""
        return built_fmu(tmp_path_factory, "beam3d", 4)

    @pytest.fixture(scope="session")
    def carried2d(tmp_path_factory):
        """beam2d, 8 elements, root driven by inputs (``--root prescribed``)."""
        return built_fmu(tmp_path_factory, "beam2d", 8, root="prescribed")

    @pytest.fixture(scope="session")
    def cart(tmp_path_factory):
        """The companion FMU Cart."""
        return built_companion(tmp_path_factory, "Cart")

    @pytest.fixture(scope="session")
    def mass_spring_damper(tmp_path_factory):
        """The companion FMU MassSpringDamper."""
        return built_companion(tmp_path_factory, "MassSpringDamper")

    @pytest.fixture(scope="session")
    def pd_controller(tmp_path_factory):
        """The companion FMU PDController."""
        return built_companion(tmp_path_factory, "PDController")

    @pytest.fixture(scope="session")
    def carried3d(tmp_path_factory):
        """beam3d, 4 elements, root driven by inputs."""
        return built_fmu(tmp_path_factory, "beam3d", 4, root="prescribed")


def libpython():
    """The shared libpython of this interpreter (a str, or None), as the README computes
    it (for hosts that must preload it)."""
    import sysconfig

    name = sysconfig.get_config_var("INSTSONAME") or ""
    path = Path(sysconfig.get_config_var("LIBDIR") or "") / name
    return str(path) if ".so" in name and path.is_file() else None


def run_isolated(body: str, timeout: float = 600.0, repository: bool = False, **values):
    """Run ``body`` in a fresh ``python -I`` outside the repository and return its result.

    The script sees ``ARGS`` (the keyword ``values``, through JSON), this module as ``H``
    and must call ``H.emit(result)`` once with a JSON-serialisable result.  The working
    directory is a new temporary directory, the repository is not on ``sys.path`` and
    ``ancf_model`` cannot be imported except from an FMU's resources - unless
    ``repository``: then the repository comes first on ``sys.path`` (a master of
    ``fmu_src.cosim`` driving FMUs, still in its own process).
    """
    reach = (f"sys.path.insert(0, {str(REPO)!r})\n" if repository
             else "H.block_repository_imports()\n")
    preamble = (f"import sys, json\nsys.path.insert(0, {str(TESTS)!r})\n"
                f"import fmu_helpers as H\n{reach}"
                "ARGS = json.loads(sys.argv[1])\n")
    script = preamble + textwrap.dedent(body)
    with tempfile.TemporaryDirectory(prefix="fmu_test_run_") as cwd:
        env = {k: v for k, v in os.environ.items() if not k.startswith("PYTHON")}
        # the extractions of fmpy and the engines' temporary files go with cwd
        env["TMPDIR"] = cwd
        proc = subprocess.run([sys.executable, "-I", "-c", script, json.dumps(values)],
                              cwd=cwd, env=env, capture_output=True, text=True,
                              timeout=timeout)
    lines = [ln for ln in proc.stdout.splitlines() if ln.startswith(RESULT)]
    if proc.returncode != 0 or len(lines) != 1:
        raise AssertionError(f"isolated run failed (exit code {proc.returncode})\n"
                             f"--- stdout\n{proc.stdout[-6000:]}\n"
                             f"--- stderr\n{proc.stderr[-6000:]}")
    return json.loads(lines[0][len(RESULT):])


# -------------------------------------------------------------------- subprocess side
def emit(result) -> None:
    """Print the result line for :func:`run_isolated`."""
    print(RESULT + json.dumps(result), flush=True)


def n_nodes(fmu) -> int:
    """Number of nodes of an FMU (the tip is ``node[n_nodes]``)."""
    return sum(v.name.startswith("node[") and v.name.endswith(".F_x")
               for v in fmu.md.modelVariables)


class _RepositoryBlocker(importlib.abc.MetaPathFinder):
    """Refuse top-level imports of the repository's packages."""

    NAMES = ("ancf_model", "fmu_src", "build_fmu")

    def find_spec(self, fullname, path=None, target=None):
        if fullname.split(".")[0] in self.NAMES:
            raise ImportError(f"{fullname} must not be importable in this test process")
        return None


def block_repository_imports() -> None:
    """Make the repository invisible (an editable install would otherwise leak in)."""
    sys.path[:] = [p for p in sys.path if Path(p or ".").resolve() != REPO]
    sys.meta_path.insert(0, _RepositoryBlocker())


#: fmpy's FMU2Slave constructor changes the process's working directory to the binary's
#: folder while it loads the library, then back to the one it saw on entry
#: (fmpy/fmi1.py).  Two threads doing that at once can leave the process in another
#: instance's extraction folder, which is deleted when that instance is freed; the next
#: FMU2Slave then fails in os.getcwd() with FileNotFoundError (seen once in CI,
#: tests/test_fmu_standard.py, instances in threads).  So loading is serialized here; a
#: host's threads still instantiate and step the instances concurrently.
_LOADING = threading.Lock()


class Fmu:
    """One FMU instance driven through fmpy's low-level FMI 2.0 API.

    Parameters
    ----------
    path : str or Path
        The .fmu file.
    name : str
        Instance name.
    unzipdir : str, optional
        Extracted FMU to reuse (default: extract into a new temporary directory).
    """

    def __init__(self, path, name: str = "instance", unzipdir=None,
                 logging_on: bool = True):
        from fmpy import extract, read_model_description
        from fmpy.fmi2 import (FMU2Slave, defaultCallbacks, fmi2CallbackFunctions,
                               fmi2CallbackLoggerTYPE)

        self.md = read_model_description(str(path))
        self.unzipdir = str(unzipdir or extract(str(path)))
        self.variables = {v.name: v for v in self.md.modelVariables}
        self.messages = []
        self._callbacks = fmi2CallbackFunctions()
        self._callbacks.logger = fmi2CallbackLoggerTYPE(self._log)
        self._callbacks.allocateMemory = defaultCallbacks.allocateMemory
        self._callbacks.freeMemory = defaultCallbacks.freeMemory
        with _LOADING:  # fmpy's library loading is not thread-safe (see _LOADING)
            self.slave = FMU2Slave(guid=self.md.guid, unzipDirectory=self.unzipdir,
                                   modelIdentifier=self.md.coSimulation.modelIdentifier,
                                   instanceName=name)
        self.slave.instantiate(callbacks=self._callbacks, loggingOn=logging_on)

    def _log(self, env, name, status, category, message):
        self.messages.append([int(status), (category or b"").decode(), message.decode()])

    def call(self, method: str, *args) -> int:
        """Call an FMU method; return the FMI status (0 OK, 2 discard, 3 error, 4 fatal)."""
        from fmpy.fmi1 import FMICallException

        try:
            getattr(self.slave, method)(*args)
        except FMICallException as exc:
            return int(exc.status)
        return 0

    def set(self, values: dict) -> None:
        """Set variables by name (Real or Integer)."""
        for name, value in values.items():
            var = self.variables[name]
            if var.type == "Integer":
                self.slave.setInteger([var.valueReference], [int(value)])
            else:
                self.slave.setReal([var.valueReference], [float(value)])

    def get(self, names) -> list:
        """Values of the named Real variables."""
        return self.slave.getReal([self.variables[n].valueReference for n in names])

    def outputs(self) -> list:
        """All outputs in value-reference order."""
        return self.slave.getReal([v.valueReference for v in self.md.modelVariables
                                   if v.causality == "output"])

    def initialize(self, parameters=None, inputs=None, start_time: float = 0.0) -> int:
        """setupExperiment, set values, enter/exit initialization; status of exit."""
        self.slave.setupExperiment(startTime=start_time)
        self.slave.enterInitializationMode()
        self.set(dict(parameters or {}, **(inputs or {})))
        return self.call("exitInitializationMode")

    def run(self, t0: float, dt: float, n_steps: int) -> float:
        """``n_steps`` communication steps t = t0 + k dt; returns the end time."""
        for k in range(n_steps):
            self.slave.doStep(t0 + k * dt, dt)
        return t0 + n_steps * dt

    def free(self, remove: bool = True) -> None:
        """Free the instance (and delete the extraction directory)."""
        self.slave.freeInstance()
        if remove:
            shutil.rmtree(self.unzipdir, ignore_errors=True)
