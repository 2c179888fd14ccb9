"""Small band solves and short simulations with OpenBLAS's default threads vs one thread.

Each configuration runs in a fresh interpreter whose environment sets
``OPENBLAS_NUM_THREADS`` (unset: OpenBLAS's default, one thread per core; or ``1``), read
by OpenBLAS when numpy and scipy load it; the runs alternate, so drifting machine load
hits both.  Measured per run (medians over the calls of that run):

* the banded Cholesky ``dpbtrf`` and the solve ``dpbtrs`` (scipy.linalg.lapack) of the
  real iteration matrices of generalized-alpha (``M / (beta h^2) + K`` at the reference,
  h = 1 ms, in LAPACK band storage) of a plate36 2 x 2 (54 unknowns, the test FMU's),
  a plate48 4 x 2 (the default plate FMU's), a plate48 8 x 4 and a 16-element beam2d;
* the wall time of short simulations: the default plate FMU's model (plate48 4 x 2,
  clamped, gravity, 0.1 s in steps of 1 ms) and the flexible pendulum (beam2d, 16
  elements, 0.1 s in steps of 1e-4 s), with ``GeneralizedAlpha.step_to``.

Prints the medians of ``--repeat`` runs of each configuration, the ratio default / one
thread, and the load average at the start.  This only measures: the library does not
set the number of threads.

Usage: ``python benchmarks/blas_threads.py [--repeat 3] [--calls 200]``
"""
from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import time

#: generalized-alpha step used for the iteration matrices [s]
H = 1e-3
PLATE = dict(length=1.0, width=0.5, thickness=0.01, youngs_modulus=7e10,
             poisson_ratio=0.33, density=2700.0, supports={"left": "clamped"})
PENDULUM = dict(length=1.2, area=0.0018, second_moment=1.215e-8, youngs_modulus=0.7e6,
                density=5540.0)


def _models(am):
    """name -> model, for the band solves."""
    return {"plate36 2x2": am.rectangular_plate("plate36", nx=2, ny=2, **PLATE),
            "plate48 4x2": am.rectangular_plate("plate48", nx=4, ny=2, **PLATE),
            "plate48 8x4": am.rectangular_plate("plate48", nx=8, ny=4, **PLATE),
            "beam2d 16": am.straight_beam("beam2d", n_elements=16, root="pinned",
                                          origin=(0.0, 0.0), direction=(1.0, 0.0),
                                          **PENDULUM)}


def _band_times(am, calls: int) -> dict:
    """Median seconds of dpbtrf and dpbtrs on each model's iteration matrix."""
    from scipy.linalg import lapack

    from ancf_model import system
    from ancf_model.solvers.dynamics import coefficients

    out = {}
    am_, _, _, beta = coefficients(1.0)
    for name, model in _models(am).items():
        if model.linear_solver != "banded":
            continue  # SuperLU on CSR storage: not a band solve
        ab = ((1.0 - am_) / (beta * H * H) * system.reduced(model, system.mass_blocks(model))
              + system.reduced(model, system.stiffness_blocks(model, model.q0)))
        b = ab[-1].copy()
        factor, solve = [], []
        for _ in range(calls):
            t0 = time.perf_counter()
            c, info = lapack.dpbtrf(ab, lower=0)
            t1 = time.perf_counter()
            lapack.dpbtrs(c, b, lower=0)
            t2 = time.perf_counter()
            factor.append(t1 - t0)
            solve.append(t2 - t1)
        assert info == 0, name
        out[f"dpbtrf {name} (n={ab.shape[1]}, u={ab.shape[0] - 1})"] = \
            statistics.median(factor)
        out[f"dpbtrs {name} (n={ab.shape[1]}, u={ab.shape[0] - 1})"] = \
            statistics.median(solve)
    return out


def _simulation_times(am) -> dict:
    """Wall seconds of the two short simulations (and their step counts)."""
    models = _models(am)
    runs = {"plate48 4x2, 0.1 s, h = 1 ms": (models["plate48 4x2"], 1e-3, (0.0, 0.0, -9.81)),
            "beam2d 16, 0.1 s, h = 1e-4 s": (models["beam2d 16"], 1e-4, (0.0, -9.81))}
    out = {}
    for name, (model, h, g) in runs.items():
        t0 = time.perf_counter()
        integ = am.GeneralizedAlpha(model, h_max=h, rho_inf=0.9, gravity=g)
        assert integ.step_to(0.1), integ.message
        out[name] = time.perf_counter() - t0
    return out


def child(calls: int) -> None:
    """One run: print the measurements as JSON."""
    import ancf_model as am

    result = _band_times(am, calls)
    result.update(_simulation_times(am))
    print(json.dumps(result))


def run(threads, calls: int) -> dict:
    """One child run with ``OPENBLAS_NUM_THREADS=threads`` (None: unset)."""
    env = dict(os.environ)
    env.pop("OPENBLAS_NUM_THREADS", None)
    if threads is not None:
        env["OPENBLAS_NUM_THREADS"] = str(threads)
    out = subprocess.run([sys.executable, __file__, "--child", "--calls", str(calls)],
                         env=env, capture_output=True, text=True, check=True, timeout=1800)
    return json.loads(out.stdout.strip().splitlines()[-1])


def main(argv=None) -> None:
    """Run the configurations alternately and print medians and ratios."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--calls", type=int, default=200)
    parser.add_argument("--child", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.child:
        child(args.calls)
        return
    load = os.getloadavg()[0]
    configs = {"default": None, "1 thread": 1}
    runs = {k: [] for k in configs}
    for _ in range(args.repeat):
        for name, threads in configs.items():
            runs[name].append(run(threads, args.calls))
    print(f"OPENBLAS_NUM_THREADS unset (default) vs 1, {os.cpu_count()} cores, load "
          f"average {load:.1f} at the start; medians of {args.repeat} runs "
          f"(band solves: median of {args.calls} calls per run)")
    print(f"  {'':58s} {'default':>11s} {'1 thread':>11s} {'ratio':>7s}")
    for key in runs["default"][0]:
        a = statistics.median(r[key] for r in runs["default"])
        b = statistics.median(r[key] for r in runs["1 thread"])
        unit, scale = ("ms", 1e3) if key.startswith("dpb") else ("s", 1.0)
        print(f"  {key:58s} {a * scale:8.4f} {unit:2s} {b * scale:8.4f} {unit:2s} "
              f"{a / b:7.2f}")


if __name__ == "__main__":
    main()
