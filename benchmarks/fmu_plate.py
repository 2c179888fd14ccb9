"""Wall time of the plate FMU driven by fmpy against the library run it wraps.

The default plate FMU (``build_fmu --element plate48``: 4 x 2 cells, the defaults: an
aluminium plate 1 m x 0.5 m x 10 mm clamped along x = 0 under gravity, internal step
1 ms, rho_inf = 1) and an 8 x 4 one, each for 1 s in communication steps of 1 ms, a
pressure of 100 Pa on the input (so that the follower load is in the loop).  The FMU runs
in a fresh interpreter outside the repository (its bundled code) with fmpy's
``FMU2Slave``; timed are the instantiation (``instantiate`` .. ``exitInitializationMode``,
the extraction apart) and the loop of 1000 ``doStep`` calls, each followed by reading
the tip.  The library is ``ancf_model.GeneralizedAlpha`` on the same model and loads:
the model and stepper construction, and 1000 ``step_to`` calls on the same grid.
Prints the medians of ``--repeat`` runs and the ratio FMU / library.

Usage: ``python benchmarks/fmu_plate.py [--repeat 3] [--sizes 4x2 8x4]``
"""
from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import ancf_model as am
import build_fmu

STOP, INTERVAL, PRESSURE = 1.0, 1e-3, 100.0  # [s], [s], [Pa]
#: the plate FMU's default parameters (fmu_src/parameters.py)
DEFAULTS = dict(length=1.0, width=0.5, thickness=0.01, youngs_modulus=7e10,
                poisson_ratio=0.33, density=2700.0, damping=0.0)
GRAVITY, H_MAX, RHO_INF = (0.0, 0.0, -9.81), 1e-3, 1.0

FMU_RUN = """
import json, sys, time
import numpy, scipy.linalg, scipy.sparse, fmpy
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave
path, stop, interval, pressure = sys.argv[1], *map(float, sys.argv[2:5])
md = read_model_description(path)
vr = {v.name: v.valueReference for v in md.modelVariables}
unzipped = extract(path)
start = time.perf_counter()
s = FMU2Slave(guid=md.guid, unzipDirectory=unzipped,
              modelIdentifier=md.coSimulation.modelIdentifier, instanceName="bench")
s.instantiate(loggingOn=False)
s.setupExperiment(startTime=0.0)
s.enterInitializationMode()
s.setReal([vr["pressure"]], [pressure])
s.exitInitializationMode()
ready = time.perf_counter()
n = round(stop / interval)
tip = [vr["tip.z"]]
for k in range(n):
    s.doStep(k * interval, interval)  # fmpy raises unless fmi2OK
    z = s.getReal(tip)[0]
done = time.perf_counter()
s.terminate(); s.freeInstance()
print(json.dumps({"instantiate": ready - start, "loop": done - ready, "tip_z": z}))
"""


def fmu_run(path: Path, workdir: str) -> dict:
    """One FMU run in a fresh ``python -I`` (repository not importable)."""
    out = subprocess.run([sys.executable, "-I", "-c", FMU_RUN, str(path), str(STOP),
                          str(INTERVAL), str(PRESSURE)], cwd=workdir, capture_output=True,
                         text=True, check=True, timeout=1800)
    return json.loads(out.stdout.strip().splitlines()[-1])


def library_run(nx: int, ny: int) -> dict:
    """The same run with ``ancf_model.GeneralizedAlpha``."""
    start = time.perf_counter()
    model = am.rectangular_plate("plate48", nx=nx, ny=ny, supports={"left": "clamped"},
                                 **DEFAULTS)
    integ = am.GeneralizedAlpha(model, h_max=H_MAX, rho_inf=RHO_INF, gravity=GRAVITY,
                                pressure=PRESSURE)
    ready = time.perf_counter()
    n = round(STOP / INTERVAL)
    for k in range(n):
        assert integ.step_to((k + 1) * INTERVAL), integ.message
        z = model.tip_point(integ.state.q)[2]
    done = time.perf_counter()
    return {"instantiate": ready - start, "loop": done - ready, "tip_z": float(z),
            "newton": integ.n_newton, "steps": integ.n_steps}


def main(argv=None) -> None:
    """Run the benchmark and print the medians and ratios."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--sizes", nargs="+", default=["4x2", "8x4"])
    args = parser.parse_args(argv)
    print(f"plate48, {STOP} s in doSteps of {INTERVAL} s, internal step {H_MAX} s, "
          f"pressure {PRESSURE} Pa, gravity; medians of {args.repeat} runs [s]")
    print(f"  {'mesh':6s} {'':12s} {'FMU':>8s} {'library':>8s} {'ratio':>6s}   "
          f"tip z(1 s) FMU / library [m]")
    with tempfile.TemporaryDirectory(prefix="ancf_fmu_bench_") as tmp:
        for size in args.sizes:
            nx, ny = (int(x) for x in size.split("x"))
            path = build_fmu.build("plate48", output=Path(tmp) / size, nx=nx, ny=ny)
            runs = {"fmu": [], "library": []}
            for _ in range(args.repeat):  # interleaved, so drifting load hits both
                runs["fmu"].append(fmu_run(path, tmp))
                runs["library"].append(library_run(nx, ny))
            for key in ("instantiate", "loop"):
                f = statistics.median(r[key] for r in runs["fmu"])
                lib = statistics.median(r[key] for r in runs["library"])
                print(f"  {size:6s} {key:12s} {f:8.3f} {lib:8.3f} {f / lib:6.2f}   "
                      + ("" if key == "instantiate" else
                         f"{runs['fmu'][0]['tip_z']:.9f} / "
                         f"{runs['library'][0]['tip_z']:.9f}"))
            lib = runs["library"][0]
            print(f"  {size:6s} library: {lib['steps']} steps, {lib['newton']} Newton "
                  f"iterations; samples FMU loop "
                  + ", ".join(f"{r['loop']:.3f}" for r in runs["fmu"]))


if __name__ == "__main__":
    main()
