"""Soak test: cost per communication step over a long run must stay flat.

The FMU (the default pendulum, ``--elements`` elements) is driven by fmpy's ``FMU2Slave``
for ``--steps`` doSteps of ``--dt`` with the communication point accumulated by summation
(``--master sum``: ``t += dt``, the round-off of t grows with t) or computed as
``t0 + k dt`` (``--master product``), in a fresh interpreter outside the repository (the
FMU's bundled code).  Every 10,000 steps it prints the CPU
time of those steps and the integrator's counters, read from the serialized FMU state
(plain JSON that holds them; nothing new is exposed).  ``--library`` runs the library
equivalent (``GeneralizedAlpha.step_to`` with the same times) as well.

Expected: CPU per 10,000 steps flat within noise, internal steps = doSteps, factorizations
O(1).  Before the fix of the internal step count, 100,000 doSteps of 1e-4 s took 24,112
split steps and 46,239 factorizations, and the CPU per 10,000 steps rose from 7.5 s to
~25 s.

Usage: ``python benchmarks/fmu_soak.py [--steps 100000] [--dt 1e-4] [--elements 8]
[--start 0.0] [--master sum|product] [--library]`` (the installed project; another
checkout with ``PYTHONPATH=<checkout>``)
"""
from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import ancf_model as am
import build_fmu

BLOCK = 10_000  # doSteps per report line
PENDULUM = dict(length=1.2, area=0.0018, second_moment=1.215e-8, youngs_modulus=0.7e6,
                density=5540.0)

FMU_RUN = """
import json, sys, time
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave
path, n, dt, t0, block = sys.argv[1], int(sys.argv[2]), float(sys.argv[3]), \\
    float(sys.argv[4]), int(sys.argv[5])
summing = sys.argv[6] == "sum"
md = read_model_description(path)
fmu = FMU2Slave(guid=md.guid, unzipDirectory=extract(path),
                modelIdentifier=md.coSimulation.modelIdentifier, instanceName="soak")
fmu.instantiate()
fmu.setupExperiment(startTime=t0)
fmu.enterInitializationMode(); fmu.exitInitializationMode()
tip = [v.valueReference for v in md.modelVariables if v.name == "tip.y"]
t, clock = t0, time.process_time()
for k in range(1, n + 1):
    fmu.doStep(t, dt)
    t = t + dt if summing else t0 + k * dt
    if k % block == 0 or k == n:
        cpu = time.process_time() - clock
        state = json.loads(bytes(fmu.serializeFMUstate(fmu.getFMUstate())))["integrator"]
        print(json.dumps({"k": k, "cpu": cpu, "t": t, "tip_y": fmu.getReal(tip)[0],
                          **{c: state[c] for c in ("n_steps", "n_factorizations",
                                                   "n_rejected")}}), flush=True)
        clock = time.process_time()
fmu.terminate(); fmu.freeInstance()
"""


def _line(kind: str, row: dict) -> str:
    return (f"{kind:8s} {row['k']:7d} doSteps  t = {row['t']:9.4f} s  CPU {row['cpu']:7.3f} s"
            f"  internal steps {row['n_steps']:7d}  factorizations "
            f"{row['n_factorizations']:6d}  rejected {row['n_rejected']}")


def fmu_soak(path: Path, args, workdir: str) -> list:
    """Run the FMU in a fresh ``python -I`` and print its report lines as they come."""
    rows = []
    command = [sys.executable, "-I", "-c", FMU_RUN, str(path), str(args.steps), str(args.dt),
               str(args.start), str(BLOCK), args.master]
    with subprocess.Popen(command, cwd=workdir, stdout=subprocess.PIPE, text=True) as proc:
        for text in proc.stdout:
            rows.append(json.loads(text))
            print(_line("fmu", rows[-1]), flush=True)
    if proc.returncode != 0:
        raise RuntimeError(f"the FMU run failed (exit code {proc.returncode})")
    return rows


def library_soak(args) -> list:
    """The same run with ``ancf_model.GeneralizedAlpha.step_to`` and summed times."""
    model = am.straight_beam("beam2d", n_elements=args.elements, root="pinned", **PENDULUM)
    integ = am.GeneralizedAlpha(model, h_max=1e-4, gravity=(0.0, -9.81), t0=args.start)
    rows, t, clock = [], args.start, time.process_time()
    for k in range(1, args.steps + 1):
        t = t + args.dt if args.master == "sum" else args.start + k * args.dt
        if not integ.step_to(t):
            raise RuntimeError(integ.message)
        if k % BLOCK == 0 or k == args.steps:
            rows.append({"k": k, "cpu": time.process_time() - clock, "t": t,
                         "n_steps": integ.n_steps, "n_factorizations": integ.n_factorizations,
                         "n_rejected": integ.n_rejected})
            print(_line("library", rows[-1]), flush=True)
            clock = time.process_time()
    return rows


def _summary(kind: str, rows: list) -> None:
    cpu = [r["cpu"] for r in rows if r["k"] % BLOCK == 0]
    if cpu:
        print(f"{kind}: CPU per {BLOCK} doSteps first {cpu[0]:.3f} s, last {cpu[-1]:.3f} s, "
              f"min {min(cpu):.3f} s, max {max(cpu):.3f} s; {rows[-1]['n_steps']} internal "
              f"steps, {rows[-1]['n_factorizations']} factorizations for {rows[-1]['k']} "
              "doSteps")


def main(argv=None) -> None:
    """Run the soak test and print the per-block figures and a summary."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--steps", type=int, default=100_000)
    parser.add_argument("--dt", type=float, default=1e-4, help="communication step [s]")
    parser.add_argument("--elements", type=int, default=8)
    parser.add_argument("--start", type=float, default=0.0, help="start time [s]")
    parser.add_argument("--master", choices=("sum", "product"), default="sum",
                        help="communication points t += dt or t0 + k dt")
    parser.add_argument("--library", action="store_true", help="also run the library")
    args = parser.parse_args(argv)
    print(f"pendulum, {args.elements} elements, {args.steps} doSteps of {args.dt} s from "
          f"t = {args.start} s (t {'summed' if args.master == 'sum' else '= t0 + k dt'}), "
          "max_internal_step 1e-4 s", flush=True)
    with tempfile.TemporaryDirectory(prefix="ancf_fmu_soak_") as tmp:
        path = build_fmu.build("beam2d", args.elements, Path(tmp) / "fmu")
        rows = {"fmu": fmu_soak(path, args, tmp)}
    if args.library:
        rows["library"] = library_soak(args)
    for kind, data in rows.items():
        _summary(kind, data)


if __name__ == "__main__":
    main()
