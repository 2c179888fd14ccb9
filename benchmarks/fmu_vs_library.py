"""Wall time of the FMU driven by fmpy against the library run it wraps.

Pendulum (the FMU's defaults), 16 elements, 1 s, communication step 1 ms, internal step
1e-4 s in both.  The FMU runs in a fresh interpreter outside the repository (its bundled
code), timed around ``fmpy.simulate_fmu`` (extraction, instantiation, 1000 doSteps and
recording every output); numpy, scipy and fmpy are imported before the clock starts, as
they are in the library run.  The library is ``ancf_model.simulate(..., dt=1e-4)`` storing
every 10th step (the same 1 ms output) and, for reference, every step.  Prints the medians
of ``--repeat`` runs and the ratio FMU / library (target <= 1.3).

Usage: ``python benchmarks/fmu_vs_library.py [--elements 16] [--repeat 3]``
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

STOP, INTERVAL, STEP = 1.0, 1e-3, 1e-4  # [s]
PENDULUM = dict(length=1.2, area=0.0018, second_moment=1.215e-8, youngs_modulus=0.7e6,
                density=5540.0, damping=0.0)

FMU_RUN = """
import json, sys, time
import numpy, scipy.linalg, scipy.sparse, fmpy
from fmpy import simulate_fmu
path, stop, interval = sys.argv[1], float(sys.argv[2]), float(sys.argv[3])
output = json.loads(sys.argv[4])  # None: every output
start = time.perf_counter()
result = simulate_fmu(path, stop_time=stop, output_interval=interval, output=output)
wall = time.perf_counter() - start
print(json.dumps({"wall": wall, "n": len(result), "tip_y": float(result["tip.y"][-1])}))
"""


def fmu_run(path: Path, workdir: str, outputs=None) -> dict:
    """One FMU simulation in a fresh ``python -I`` (repository not importable),
    recording ``outputs`` (names; None: every output, fmpy's default)."""
    out = subprocess.run([sys.executable, "-I", "-c", FMU_RUN, str(path), str(STOP),
                          str(INTERVAL), json.dumps(outputs)], cwd=workdir,
                         capture_output=True, text=True, check=True, timeout=600)
    return json.loads(out.stdout.strip().splitlines()[-1])


def library_run(n_elements: int, save_every: int) -> dict:
    """The same simulation with ``ancf_model.simulate``."""
    model = am.straight_beam("beam2d", n_elements=n_elements, root="pinned",
                             origin=(0.0, 0.0), direction=(1.0, 0.0), **PENDULUM)
    start = time.perf_counter()
    sim = am.simulate(model, t_end=STOP, dt=STEP, gravity=(0.0, -9.81), rho_inf=1.0,
                      save_every=save_every)
    return {"wall": time.perf_counter() - start, "n": len(sim.t),
            "tip_y": float(sim.tip[-1, 1])}


def main(argv=None) -> None:
    """Run the benchmark and print the medians and ratios."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--elements", type=int, default=16)
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args(argv)
    with tempfile.TemporaryDirectory(prefix="ancf_fmu_bench_") as tmp:
        path = build_fmu.build("beam2d", args.elements, Path(tmp) / "fmu")
        runs = {"fmu": [], "library (1 ms output)": [], "library (every step)": []}
        for _ in range(args.repeat):  # interleaved, so drifting machine load hits all
            runs["fmu"].append(fmu_run(path, tmp))
            runs["library (1 ms output)"].append(library_run(args.elements, 10))
            runs["library (every step)"].append(library_run(args.elements, 1))
    medians = {k: statistics.median(r["wall"] for r in v) for k, v in runs.items()}
    print(f"pendulum, {args.elements} elements, {STOP} s, communication step "
          f"{INTERVAL} s, internal step {STEP} s; medians of {args.repeat} runs")
    for name, value in medians.items():
        samples = ", ".join(f"{r['wall']:.3f}" for r in runs[name])
        print(f"  {name:24s} {value:7.3f} s   ({samples}; {runs[name][0]['n']} samples, "
              f"final tip y {runs[name][0]['tip_y']:.6f} m)")
    for name in ("library (1 ms output)", "library (every step)"):
        print(f"  ratio FMU / {name}: {medians['fmu'] / medians[name]:.3f}")


if __name__ == "__main__":
    main()
