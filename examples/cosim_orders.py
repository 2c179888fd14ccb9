"""Convergence of the co-simulation masters against the monolithic library models.

Builds the FMUs, runs each coupled system of ``fmu_src.cosim.systems`` (cart + carried
beam, beam hanging from a mass-spring, PD-controlled tip) with every scheme at several
communication steps, compares with the system's one-model twin in ``ancf_model`` and
prints one Markdown table per system: the largest error over the observed positions
and output times [m] at each step, the observed order (least-squares slope of log
error over log step), the scheme's theoretical order and the order expected on that
system (first order wherever a carried beam's inertia closes an algebraic loop, see
``tests/test_cosim_master.py``).  Then the iterative scheme on the PD-controlled tip
with the communication step equal to the internal step, where its converged coupling
is the monolithic model's own trapezoidal step: its difference to the monolithic
model at several coupling tolerances.

    python examples/cosim_orders.py [--elements 4] [--stop-time 0.4] [--output DIR]
"""
from __future__ import annotations

import argparse
import tempfile
import time

from fmu_src.cosim import systems

SCHEMES = [("jacobi", "constant"), ("gauss_seidel", "constant"), ("jacobi", "extrapolated"),
           ("gauss_seidel", "extrapolated"), ("iterative", "constant"),
           ("iterative", "extrapolated")]
STEPS = [4e-3, 2e-3, 1e-3]  # [s]
OUTPUT = 0.04  # [s]
RTOLS = [1e-4, 1e-6, 1e-8]  # coupling tolerances of the iterative scheme's check
#: the theoretical order of each scheme: a zero-order hold is first order, the line
#: through the last two values (Jacobi, Gauss-Seidel) and the trapezoidal rule of the
#: converged iteration second order
THEORY = {"constant": 1, "extrapolated": 2}
#: systems whose carried beam's reaction depends on the carrier's acceleration
INERTIA_LOOP = ("CartBeam", "SpringPendulum")


def expected(name: str, inputs: str) -> int:
    """The order expected of ``inputs`` on the system ``name``: the theory's, or 1
    where the held root acceleration lags the reaction by half a step."""
    return 1 if name in INERTIA_LOOP else THEORY[inputs]


def specs(n_elements: int, stop_time: float, kd: float) -> dict:
    """The systems studied, by name."""
    common = dict(n_elements=n_elements, stop_time=stop_time)
    return {"CartBeam": systems.CartBeam(**common),
            "SpringPendulum": systems.SpringPendulum(**common),
            "PdTip": systems.PdTip(kd=kd, **common)}


def table(name: str, rows: dict, steps) -> str:
    """One Markdown table: scheme, errors at each step, observed order, theory,
    expected here, sweeps per step."""
    head = " | ".join(f"h = {h * 1e3:g} ms" for h in steps)
    lines = [f"**{name}**", "", f"| scheme | {head} | observed order | theory | "
             "expected here | doSteps per step |", "|---" * (len(steps) + 5) + "|"]
    for scheme, res in rows.items():
        inputs = scheme.split("/")[1]
        errors = " | ".join(f"{e:.2e}" for e in res["errors"])
        sweeps = "/".join(f"{k:.1f}" for k in res["iterations"])
        lines.append(f"| {scheme} | {errors} | {res['order']:.2f} | {THEORY[inputs]} | "
                     f"{expected(name, inputs)} | {sweeps} |")
    return "\n".join(lines)


def tolerance_check(spec, fmus, reference, rtols=RTOLS) -> list:
    """The iterative scheme (trapezoidal) on ``spec`` with the communication step equal
    to the internal step, at each coupling tolerance: ``[(rtol, largest difference to
    the monolithic ``reference`` [m], doSteps per step)]``."""
    from fmu_src.cosim import simulate

    rows = []
    for rtol in rtols:
        run_ = simulate(spec.system(fmus), "iterative", "extrapolated",
                        step_size=spec.max_internal_step, output_interval=OUTPUT,
                        rtol=rtol)
        if not run_.success:
            raise RuntimeError(f"iterative at rtol = {rtol}: {run_.message}")
        error = max(float(abs(run_[k] - reference[k]).max()) for k in spec.observed)
        rows.append((rtol, error, run_.stats["iterations"] / run_.stats["steps"]))
    return rows


def run(output, n_elements: int = 4, stop_time: float = 0.4, kd: float = 20.0,
        schemes=SCHEMES, steps=STEPS, names=None, fmus=None, rtols=RTOLS) -> dict:
    """Build the FMUs into ``output`` (or use ``fmus``, :func:`systems.build_fmus` of
    ``n_elements``), run the studies of the systems ``names`` (default all), print the
    tables; with ``PdTip`` among them and ``rtols`` not empty, also the iterative
    scheme's :func:`tolerance_check`.

    Returns ``{system: {"scheme/inputs": convergence result}}`` and, with the check,
    ``{"tolerance": [(rtol, error [m], doSteps per step), ...]}``.
    """
    fmus = systems.build_fmus(output, n_elements) if fmus is None else fmus
    out = {}
    for name, spec in specs(n_elements, stop_time, kd).items():
        if names is not None and name not in names:
            continue
        reference, rows, started = None, {}, time.perf_counter()
        for algorithm, inputs in schemes:
            res = systems.convergence(spec, fmus, algorithm, inputs, steps,
                                      output_interval=OUTPUT, reference=reference)
            reference = res.pop("reference")
            rows[f"{algorithm}/{inputs}"] = res
        print(table(name, rows, steps))
        print(f"\n({time.perf_counter() - started:.0f} s)\n", flush=True)
        out[name] = rows
        if name == "PdTip" and rtols:
            out["tolerance"] = tolerance_check(spec, fmus, reference, rtols)
            print(f"**PdTip, iterative/extrapolated, h = internal step = "
                  f"{spec.max_internal_step * 1e3:g} ms**\n\n| rtol | largest difference "
                  f"to the monolithic model [m] | doSteps per step |\n|---|---|---|")
            for rtol, error, sweeps in out["tolerance"]:
                print(f"| {rtol:.0e} | {error:.2e} | {sweeps:.2f} |", flush=True)
    return out


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--elements", type=int, default=4, help="beam elements")
    parser.add_argument("--stop-time", type=float, default=0.4, help="horizon [s]")
    parser.add_argument("--kd", type=float, default=20.0,
                        help="derivative gain of the PD tip [N s/m]")
    parser.add_argument("--output", default=None, help="folder for the FMUs "
                        "(default: a temporary one)")
    parser.add_argument("--systems", nargs="+", default=None,
                        choices=["CartBeam", "SpringPendulum", "PdTip"],
                        help="the systems to study (default: all)")
    args = parser.parse_args(argv)
    options = dict(n_elements=args.elements, stop_time=args.stop_time, kd=args.kd,
                   names=args.systems)
    if args.output:
        run(args.output, **options)
    else:
        with tempfile.TemporaryDirectory(prefix="cosim_orders_") as tmp:
            run(tmp, **options)


if __name__ == "__main__":
    main()
