"""Several FMUs in one process, and the FMU away from the repository.

pythonfmu 0.7 runs all FMUs of a process in one interpreter and reuses a slave module by
name, so each build has its own slave module and bundle package; these tests check that
an 8- and a 16-element FMU side by side, and one FMU simulated twice, each run their own
code and give the same numbers as when run alone.
"""
import os
import shutil
import subprocess
import sys
import sysconfig
from pathlib import Path

import pytest

from fmu_helpers import (REPO, fmu2d, fmu2d_16, fmu2d_pythonfmu, libpython,  # noqa: F401
                         run_isolated)

DT = 1e-3  # communication step [s]
N_STEPS = 40

MODULES = """
def modules():
    found = {}
    for name, module in sorted(sys.modules.items()):
        top = name.split(".")[0]
        if top.startswith(("ancf_beam_", "_ancf_fmu_", "ancf_model", "fmu_src")):
            found[name] = getattr(module, "__file__", None)
    return found
"""

SIDE_BY_SIDE = MODULES + """
fmus = [H.Fmu(path, f"beam{i}") for i, path in enumerate(ARGS["fmus"])]
for f, force in zip(fmus, ARGS["forces"]):
    f.initialize({}, {f"node[{H.n_nodes(f)}].F_y": force})
for k in range(ARGS["n"]):
    for f in fmus:
        f.slave.doStep(k * ARGS["dt"], ARGS["dt"])
H.emit({"outputs": [f.outputs() for f in fmus], "modules": modules(),
        "dirs": [f.unzipdir for f in fmus]})
"""

ALONE = """
f = H.Fmu(ARGS["fmu"], "alone")
f.initialize({}, {f"node[{H.n_nodes(f)}].F_y": ARGS["force"]})
f.run(0.0, ARGS["dt"], ARGS["n"])
H.emit(f.outputs())
"""


def test_two_different_fmus_side_by_side(fmu2d, fmu2d_16):
    paths, forces = [str(fmu2d), str(fmu2d_16)], [-0.2, 0.1]
    both = run_isolated(SIDE_BY_SIDE, fmus=paths, forces=forces, dt=DT, n=N_STEPS)
    alone = [run_isolated(ALONE, fmu=p, force=f, dt=DT, n=N_STEPS)
             for p, f in zip(paths, forces)]
    assert [len(y) for y in both["outputs"]] == [2 * 9 + 10, 2 * 17 + 10]
    assert both["outputs"] == alone
    modules = both["modules"]
    slaves = [n for n in modules if n.startswith("ancf_beam_")]
    libraries = [n for n in modules if n.endswith(".ancf_model")]
    assert len(slaves) == 2 and len(libraries) == 2
    assert not any(n.split(".")[0] in ("ancf_model", "fmu_src") for n in modules)
    for directory in both["dirs"]:  # each FMU's code comes from its own resources
        assert sum(str(f).startswith(directory) for f in modules.values()
                   if f and "ancf_beam_" in f) == 1


TWICE = MODULES + """
from fmpy import simulate_fmu
first = H.Fmu(ARGS["fmu"], "only instantiated")  # imports part of its bundle, then
first.free()                                     # its directory is deleted
runs = []
for stop, youngs in ((0.02, 0.7e6), (0.02, 0.7e6), (0.02, 1.4e6)):
    result = simulate_fmu(ARGS["fmu"], stop_time=stop, output_interval=ARGS["dt"],
                          start_values={"youngs_modulus": youngs},
                          output=["tip.x", "tip.y", "energy.strain"])
    runs.append([result[n].tolist() for n in ("tip.x", "tip.y", "energy.strain")])
H.emit({"runs": runs, "modules": modules()})
"""


def test_the_same_fmu_simulated_twice(fmu2d):
    result = run_isolated(TWICE, fmu=str(fmu2d), dt=DT)
    first, second, stiffer = result["runs"]
    assert first == second
    assert stiffer != first  # the second instantiation really ran with its parameters
    slaves = [n for n in result["modules"] if n.startswith("ancf_beam_")]
    assert len(slaves) == 1


SMOKE = MODULES + """
import os
from fmpy import simulate_fmu
result = simulate_fmu(ARGS["fmu"], stop_time=0.05, output_interval=1e-3)
files = [f for f in modules().values() if f]
H.emit({"tip_y": result["tip.y"].tolist(), "files": files, "cwd": os.getcwd(),
        "path": sys.path})
"""


def test_copied_fmu_runs_from_a_fresh_interpreter_outside_the_repository(fmu2d,
                                                                         tmp_path):
    copy = tmp_path / "elsewhere" / fmu2d.name
    copy.parent.mkdir()
    shutil.copy(fmu2d, copy)
    assert REPO not in copy.parents
    result = run_isolated(SMOKE, fmu=str(copy))
    assert len(result["tip_y"]) == 51 and result["tip_y"][-1] < 0.0  # it falls
    assert result["files"] and not any(f.startswith(str(REPO)) for f in result["files"])
    assert str(REPO) not in result["path"]


C_HOST_FMPY = """
f = H.Fmu(ARGS["fmu"], "reference")
f.initialize()
f.run(0.0, ARGS["dt"], ARGS["n"])
H.emit({"tip": f.get(["tip.x", "tip.y"]), "vr": f.variables["tip.x"].valueReference})
"""


@pytest.mark.skipif(not sys.platform.startswith("linux") or shutil.which("cc") is None
                    or libpython() is None,
                    reason="needs Linux, a C compiler and a shared libpython")
@pytest.mark.parametrize("binary, preload", [
    ("native", True),       # the README's environment
    ("native", False),      # the native binary loads libpython itself (build-time hint)
    ("pythonfmu", True),    # PythonFMU's binary needs the preloaded interpreter
])
def test_non_python_host(binary, preload, tmp_path, request):
    """The C host of fmu_src/examples gives fmpy's numbers, bit for bit."""
    import fmpy

    fmu = request.getfixturevalue("fmu2d" if binary == "native" else "fmu2d_pythonfmu")
    host = tmp_path / "c_host"
    headers = Path(fmpy.__file__).parent / "c-code"
    subprocess.run(["cc", "-O1", f"-I{headers}", "-o", str(host),
                    str(REPO / "fmu_src" / "examples" / "c_host.c"), "-ldl"],
                   check=True, timeout=120)
    unzipped = tmp_path / "fmu"
    shutil.unpack_archive(fmu, unzipped, "zip")
    reference = run_isolated(C_HOST_FMPY, fmu=str(fmu), dt=DT, n=20)
    env = {"PATH": os.environ.get("PATH", ""),
           "PYTHONPATH": sysconfig.get_paths()["purelib"]}
    if preload:
        env.update(LD_PRELOAD=libpython(), PYTHONHOME=sys.base_prefix)
    run = subprocess.run([str(host), str(unzipped), "AncfBeam2D", "20", str(DT),
                          str(reference["vr"])], env=env, capture_output=True, text=True,
                         timeout=300)
    assert run.returncode == 0, run.stdout + run.stderr
    last = run.stdout.strip().splitlines()[-1].split()
    assert last[:2] == ["status", "0"]
    assert [float(last[5]), float(last[6])] == reference["tip"]  # same code, same numbers


FIX = """
import ctypes
f = H.Fmu(ARGS["fmu"], "fixed")
f.initialize()
package = [m for m in sys.modules if m.startswith("_ancf_fmu_") and "." not in m][0]
fix = sys.modules[package + ".pythonfmu_fix"]
config = json.load(open(f.unzipdir + "/resources/ancf_fmu.json"))
library = f.unzipdir + "/binaries/linux64/AncfBeam2D.so"
base = fix._load_base(library)
block = ctypes.c_void_p.from_address(base + config["pystate_fix"]["offset"] + 8).value
counts = [ctypes.c_int32.from_address(block + k).value for k in (8, 12)]
second = H.Fmu(ARGS["fmu"], "second", unzipdir=f.unzipdir)   # idempotent per library
counts_after = [ctypes.c_int32.from_address(block + k).value for k in (8, 12)]
H.emit({"counts": counts, "counts_after": counts_after,
        "again": fix.balance_pystate(library, config["pystate_fix"]["offset"])})
"""


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="Linux binary only")
def test_pythonfmu_unload_work_around_is_applied_once(fmu2d_pythonfmu):
    """The binary's static shared pointer holds use count 2, so both releases balance."""
    result = run_isolated(FIX, fmu=str(fmu2d_pythonfmu))
    assert result["counts"] == [2, 1]  # use count raised once, weak count untouched
    assert result["counts_after"] == [2, 1]
    assert result["again"] == "already fixed"



CYCLES = """
for k in range(12):
    f = H.Fmu(ARGS["fmu"], f"refused{k}")
    assert f.initialize({"youngs_modulus": -1.0}) == ARGS["status"]
    f.free()
H.emit("survived")
"""


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="Linux binary only")
@pytest.mark.parametrize("binary, status", [("native", 3), ("pythonfmu", 4)])
def test_refused_initializations_followed_by_unload_do_not_crash(binary, status, request):
    """Regression: pythonfmu 0.7's interpreter-guard thread could still be running when a
    host freed and unloaded an FMU right after a refused initialization; on a loaded
    machine about half of such processes died with SIGSEGV.  The slave marks the library
    RTLD_NODELETE.  Three such processes run concurrently (to load the machine): without
    the fix at least one of them crashed in each of 3 trials (1.2 s each).  The native
    binary (fmi2Error, status 3) has no thread and must survive unloading as well."""
    from concurrent.futures import ThreadPoolExecutor

    fmu = request.getfixturevalue("fmu2d" if binary == "native" else "fmu2d_pythonfmu")
    with ThreadPoolExecutor(3) as pool:
        runs = [pool.submit(run_isolated, CYCLES, fmu=str(fmu), status=status)
                for _ in range(3)]
        assert [run.result() for run in runs] == ["survived"] * 3
