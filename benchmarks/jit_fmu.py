"""The compiled time loop inside the FMU (issue 10): cold start, doStep loop, end to end.

The FMU of the pendulum (its defaults, ``--elements`` elements, internal step 1e-4 s) is
built once.  Printed:

1. instantiate + first doStep (1 ms) in a fresh interpreter, from a fresh extraction:
   with numba's cache hit (the cache shipped in the FMU) on a host like the build host,
   the first time (empty user caches: the shipped numba cache is copied into the user's,
   the bundle's bytecode compiled and cached, ``fmu_src/runtime/bytecode.py``) and again
   (the user caches as that left them: a host that ran the FMU before), and with the
   numba cache missed (the shipped cache removed: another CPU, Python or numba compiles
   once, into the user cache);
2. the doStep loop (1000 communication steps of 1 ms, fmpy's ``FMU2Slave`` in this
   process, timed around the loop) against Exudyn's ``SolveDynamic`` of the same problem
   (bar <= 0.5) and the compiled library's ``simulate`` (1 ms output), and split per
   doStep into the library's own ``GeneralizedAlpha.step_to`` loop (1000 calls of 1 ms:
   what the FMU runs) and the FMI glue (the rest: fmpy, the binary, the slave), next to
   the floor of any pythonfmu FMU, a trivial PythonFMU 0.7 slave whose doStep does
   nothing; medians of ``--repeats`` interleaved runs;
3. ``fmpy.simulate_fmu`` end to end (1 s, recording the tip outputs ``tip.x``, ``tip.y``
   only, as the bar says; fmpy's defaults otherwise: extraction, modelDescription
   validation, instantiation, 1000 doSteps) in a fresh interpreter, the user's caches
   as a first run left them (that run not counted), against the compiled
   library run of the same simulation (``simulate``, 1 ms output), both ways: end to end
   in a fresh interpreter too (from ``import ancf_model`` on: numba's import, its start
   and the cache load are paid by both; the bar), and warm in this process (numba
   started and the loop loaded; for reference).  numpy and scipy are imported before
   every clock starts.

Usage: ``python benchmarks/jit_fmu.py [--elements 16] [--repeats 3]``
"""
import argparse
import contextlib
import io
import json
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
import warnings
from pathlib import Path

import ancf_model as am
import build_fmu
from exudyn_pendulum import run_exudyn_pendulum
from fmu_vs_library import INTERVAL, PENDULUM, STEP, STOP, fmu_run, library_run

TIP = ["tip.x", "tip.y"]

COLD = r"""
import glob, json, os, shutil, sys, time
import numpy, scipy.linalg, scipy.sparse, fmpy
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave
path, miss = sys.argv[1], sys.argv[2] == "miss"
unzipdir = extract(path)
if miss:
    for folder in glob.glob(os.path.join(unzipdir, "resources", "_ancf_jit_*", "numba_cache")):
        shutil.rmtree(folder)
md = read_model_description(unzipdir)
t0 = time.perf_counter()
fmu = FMU2Slave(guid=md.guid, unzipDirectory=unzipdir,
                modelIdentifier=md.coSimulation.modelIdentifier, instanceName="cold")
fmu.instantiate()
fmu.setupExperiment(startTime=0.0)
fmu.enterInitializationMode()
fmu.exitInitializationMode()
t1 = time.perf_counter()
fmu.doStep(currentCommunicationPoint=0.0, communicationStepSize=1e-3)
t2 = time.perf_counter()
print(json.dumps([t1 - t0, t2 - t1]))
"""

LIBRARY_RUN = r"""
import json, sys, time
import numpy, scipy.linalg, scipy.sparse
n, stop, step, pendulum = int(sys.argv[1]), float(sys.argv[2]), float(sys.argv[3]), \
    json.loads(sys.argv[4])
start = time.perf_counter()
import ancf_model as am
model = am.straight_beam("beam2d", n_elements=n, root="pinned", origin=(0.0, 0.0),
                         direction=(1.0, 0.0), **pendulum)
sim = am.simulate(model, t_end=stop, dt=step, gravity=(0.0, -9.81), rho_inf=1.0,
                  save_every=10)
wall = time.perf_counter() - start
print(json.dumps({"wall": wall, "path": sim.stats["path"], "tip_y": float(sim.tip[-1, 1])}))
"""

TRIVIAL = '''
from pythonfmu import Fmi2Causality, Fmi2Slave, Real


class Trivial(Fmi2Slave):
    """One output, a doStep that does nothing."""

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.y = 0.0
        self.register_variable(Real("y", causality=Fmi2Causality.output))

    def do_step(self, current_time, step_size):
        return True
'''


def cold(fmu, miss, caches):
    """Instantiate (through initialization) and first-doStep times [s], fresh interpreter,
    with the user's caches (numba's, the bundle's bytecode) in the folder ``caches``."""
    with tempfile.TemporaryDirectory() as tmp:
        env = {k: v for k, v in os.environ.items() if not k.startswith("PYTHON")}
        env.update(NUMBA_CACHE_DIR=str(Path(caches) / "numba"), TMPDIR=tmp,
                   XDG_CACHE_HOME=str(Path(caches) / "xdg"))
        out = subprocess.run([sys.executable, "-I", "-c", COLD, str(fmu),
                              "miss" if miss else "hit"], cwd=tmp, env=env,
                             capture_output=True, text=True, check=True, timeout=900)
    return json.loads(out.stdout.strip().splitlines()[-1])


def do_step_loop(unzipdir, steps=1000):
    """Wall time [s] of ``steps`` doSteps of 1 ms (after initialization), in this process."""
    from fmpy import read_model_description
    from fmpy.fmi2 import FMU2Slave
    md = read_model_description(unzipdir)
    slave = FMU2Slave(guid=md.guid, unzipDirectory=unzipdir,
                      modelIdentifier=md.coSimulation.modelIdentifier, instanceName="loop")
    slave.instantiate()
    slave.setupExperiment(startTime=0.0)
    slave.enterInitializationMode()
    slave.exitInitializationMode()
    start = time.perf_counter()
    for k in range(steps):
        slave.doStep(currentCommunicationPoint=k * 1e-3, communicationStepSize=1e-3)
    wall = time.perf_counter() - start
    slave.terminate()
    slave.freeInstance()
    return wall


def step_to_loop(n):
    """Wall time [s] of 1000 ``GeneralizedAlpha.step_to`` calls of 1 ms (the FMU's call)."""
    model = am.straight_beam("beam2d", n_elements=n, root="pinned", origin=(0.0, 0.0),
                             direction=(1.0, 0.0), **PENDULUM)
    integ = am.GeneralizedAlpha(model, h_max=STEP, rho_inf=1.0, gravity=(0.0, -9.81))
    start = time.perf_counter()
    for k in range(1, 1001):
        integ.step_to(k * INTERVAL)
    return time.perf_counter() - start


def exudyn(n):
    with contextlib.redirect_stdout(io.StringIO()), warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)
        return run_exudyn_pendulum(n, STEP)["wall_time"]


def library_cold(n, workdir):
    """The library run end to end in a fresh interpreter (this one's environment)."""
    out = subprocess.run([sys.executable, "-c", LIBRARY_RUN, str(n), str(STOP), str(STEP),
                          json.dumps(PENDULUM)], cwd=workdir, capture_output=True,
                         text=True, check=True, timeout=600)
    result = json.loads(out.stdout.strip().splitlines()[-1])
    assert result["path"] == "numba", result
    return result


def trivial_fmu(folder):
    """A PythonFMU 0.7 slave whose doStep does nothing, built with ``pythonfmu build``."""
    script = Path(folder) / "Trivial.py"
    script.write_text(TRIVIAL, encoding="utf-8")
    subprocess.run([sys.executable, "-m", "pythonfmu", "build", "-f", str(script), "-d",
                    str(folder)], check=True, capture_output=True, timeout=600)
    return Path(folder) / "Trivial.fmu"


def floor_per_step(fmu, workdir):
    """Median doStep time [s] of ``fmu`` (fresh interpreter: PythonFMU's binary crashes
    at unload, see fmu_src/runtime/pythonfmu_fix.py)."""
    code = ("import json, sys; sys.path.insert(0, sys.argv[2]); import jit_fmu\n"
            "from fmpy import extract\nu = extract(sys.argv[1])\n"
            "print(json.dumps([jit_fmu.do_step_loop(u, 10000) / 10000 for _ in range(3)]),"
            " flush=True)\nimport os; os._exit(0)")
    out = subprocess.run([sys.executable, "-c", code, str(fmu), str(Path(__file__).parent)],
                         cwd=workdir, capture_output=True, text=True, check=True, timeout=600)
    return statistics.median(json.loads(out.stdout.strip().splitlines()[-1]))


def cold_start(fmu, repeats):
    """Section 1: first instantiation on a host (empty user caches: the shipped numba
    cache is copied, the bundle compiled), again (the caches as a first run left them),
    and a numba cache miss (the shipped cache removed)."""
    print("== instantiate + first doStep, fresh interpreter and extraction [s] ==")
    with tempfile.TemporaryDirectory() as again:
        cold(fmu, False, again)  # fills the user caches of "again"
        for label, miss, shared in (("cache hit, first on the host", False, None),
                                    ("cache hit, again", False, again),
                                    ("cache miss", True, None)):
            runs = []
            for _ in range(repeats if not miss else 1):
                with tempfile.TemporaryDirectory() as fresh:
                    runs.append(cold(fmu, miss, shared or fresh))
            print(f"  {label:>28}: instantiate {statistics.median(r[0] for r in runs):.2f}, "
                  f"first doStep {statistics.median(r[1] for r in runs):.2f}", flush=True)


def loop_section(fmu, n, repeats, tmp):
    """Section 2: the doStep loop against Exudyn and the library, split per doStep."""
    from fmpy import extract
    unzipdir = extract(str(fmu), unzipdir=str(Path(tmp) / "x"))
    do_step_loop(unzipdir)  # warm: imports and cache load
    step_to_loop(n)
    walls = {"fmu": [], "exudyn": [], "library": [], "step_to": []}
    for _ in range(repeats):
        walls["fmu"].append(do_step_loop(unzipdir))
        walls["exudyn"].append(exudyn(n))
        walls["library"].append(library_run(n, 10)["wall"])
        walls["step_to"].append(step_to_loop(n))
    med = {k: statistics.median(v) for k, v in walls.items()}
    ratio = med["fmu"] / med["exudyn"]
    floor = floor_per_step(trivial_fmu(tmp), tmp)
    print(f"== doStep loop, 1000 x 1 ms, median of {repeats} [s] ==\n"
          f"  FMU {med['fmu']:.3f}, Exudyn {med['exudyn']:.3f}, library simulate "
          f"{med['library']:.3f}; FMU/Exudyn {ratio:.2f} "
          f"{'PASS' if ratio <= 0.5 else 'FAIL'} (<= 0.5)\n"
          f"  per doStep [ms]: FMU {med['fmu']:.3f} = step_to {med['step_to']:.3f} + glue "
          f"{med['fmu'] - med['step_to']:.3f}; a trivial PythonFMU slave's doStep "
          f"{floor * 1e3:.3f}", flush=True)
    shutil.rmtree(unzipdir, ignore_errors=True)


def end_to_end(fmu, n, repeats):
    """Section 3: simulate_fmu (tip outputs) against the library, cold and warm."""
    ends = {"fmu": [], "cold": [], "warm": []}
    with tempfile.TemporaryDirectory() as work:
        fmu_run(fmu, work, TIP)  # the user's caches as after a first run (not counted)
        library_cold(n, work)
        for _ in range(repeats):
            ends["fmu"].append(fmu_run(fmu, work, TIP)["wall"])
            ends["cold"].append(library_cold(n, work)["wall"])
            ends["warm"].append(library_run(n, 10)["wall"])
    end = {k: statistics.median(v) for k, v in ends.items()}
    cold_ratio, warm_ratio = end["fmu"] / end["cold"], end["fmu"] / end["warm"]
    print(f"== fmpy.simulate_fmu end to end (tip outputs) vs the compiled library, median "
          f"of {repeats} [s] ==\n  FMU {end['fmu']:.3f}; library end to end in a fresh "
          f"interpreter {end['cold']:.3f}: ratio {cold_ratio:.2f} "
          f"{'PASS' if cold_ratio <= 1.3 else 'FAIL'} (<= 1.3); library warm in this "
          f"process {end['warm']:.3f}: ratio {warm_ratio:.2f}")


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--elements", type=int, default=16)
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args(argv)
    n = args.elements
    print(f"numba {am.jit.numba_version()}, {time.strftime('%Y-%m-%d')}, load average "
          f"{os.getloadavg()[0]:.2f}, {n} elements")
    with tempfile.TemporaryDirectory() as tmp:
        fmu = build_fmu.build("beam2d", n, tmp)
        cold_start(fmu, args.repeats)
        print(f"  (load average {os.getloadavg()[0]:.2f})")
        loop_section(fmu, n, args.repeats, tmp)
        print(f"  (load average {os.getloadavg()[0]:.2f})")
        end_to_end(fmu, n, args.repeats)
    print(f"load average {os.getloadavg()[0]:.2f} at the end")


if __name__ == "__main__":
    main()
