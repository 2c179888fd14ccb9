"""Cost of the FMU state calls of the default beam FMU, driven by fmpy in this process.

Builds the FMU (``build_fmu.build`` with its defaults unless told otherwise: ``beam2d``,
8 elements, the native binary where a C compiler exists) into a temporary directory,
initializes it, takes 20 communication steps of 1 ms and then times, ``--calls`` times
per run and over ``--repeats`` runs (the median of each run, then the median, the
lowest and the highest of those medians printed):

* ``fmi2GetFMUstate`` (a new state each time; the free is not timed);
* ``fmi2SetFMUstate`` in a rollback: the state saved at t = 20 ms set after one doStep
  of 1 ms from there (the doStep not timed);
* ``fmi2SerializeFMUstate`` (fmpy's ``serializeFMUstate``: size, then the bytes);
* ``fmi2DeSerializeFMUstate`` of those bytes (the free not timed);
* ``fmi2SetFMUstate`` of a deserialized state, in the same rollback;
* ``fmi2DoStep`` of 1 ms after each rollback, for scale.

Each rollback is checked: the doStep after it must give the outputs of the first doStep
from the saved state bit for bit.

    python benchmarks/fmu_state.py [--repeats 7] [--calls 50] [--elements 8]
                                   [--element beam2d] [--binary auto] [--fmu A.fmu ...]

With ``--fmu`` (repeatable) the given FMUs are timed instead, their runs interleaved in
this process (e.g. FMUs built from two trees: a before/after comparison under the same
load, with the ratio of each median to the first FMU's).
"""
from __future__ import annotations

import argparse
import statistics
import tempfile
import time
from pathlib import Path

from cosim import _load as load_average

STEP = 1e-3  # communication step [s]
WARM = 20  # communication steps before the state is saved


def _open(path: Path, tmp: Path):
    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Slave

    unzipdir = extract(str(path), unzipdir=str(tmp))
    md = read_model_description(unzipdir)
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=unzipdir,
                    modelIdentifier=md.coSimulation.modelIdentifier, instanceName="bench")
    outputs = [v.valueReference for v in md.modelVariables if v.causality == "output"
               and v.type == "Real"]
    return fmu, outputs


def _timed(call, *args):
    t0 = time.perf_counter()
    result = call(*args)
    return time.perf_counter() - t0, result


def _run(fmu, outputs, saved, t_saved, reference, calls: int) -> dict:
    """One run: ``calls`` timings of each call; medians [s]."""
    times = {k: [] for k in ("get", "set", "serialize", "deserialize", "set deserialized",
                             "doStep")}

    def rollback(state, key):
        fmu.doStep(currentCommunicationPoint=t_saved, communicationStepSize=STEP)
        dt, _ = _timed(fmu.setFMUstate, state)
        times[key].append(dt)
        dt, _ = _timed(fmu.doStep, t_saved, STEP)
        times["doStep"].append(dt)
        if fmu.getReal(outputs) != reference:
            raise RuntimeError("the doStep after a rollback differs from the first one")
        fmu.setFMUstate(saved)

    for _ in range(calls):
        dt, state = _timed(fmu.getFMUstate)
        times["get"].append(dt)
        fmu.freeFMUstate(state)
        rollback(saved, "set")
        dt, blob = _timed(fmu.serializeFMUstate, saved)
        times["serialize"].append(dt)
        dt, state = _timed(fmu.deSerializeFMUstate, blob)
        times["deserialize"].append(dt)
        rollback(state, "set deserialized")
        fmu.freeFMUstate(state)
    return {k: statistics.median(v) for k, v in times.items()}


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--repeats", type=int, default=7)
    parser.add_argument("--calls", type=int, default=50)
    parser.add_argument("--elements", type=int, default=8)
    parser.add_argument("--element", default="beam2d")
    parser.add_argument("--binary", default="auto")
    parser.add_argument("--fmu", action="append", type=Path, default=[],
                        help="time this FMU (built before, e.g. from another tree) instead "
                             "of building one; repeatable: the runs are interleaved")
    args = parser.parse_args(argv)
    import build_fmu

    with tempfile.TemporaryDirectory(prefix="bench_fmu_state_") as tmp:
        paths = args.fmu or [build_fmu.build(args.element, args.elements, tmp,
                                             binary=args.binary)]
        fmus = [_started(path, Path(tmp) / str(k)) for k, path in enumerate(paths)]
        runs = [[] for _ in fmus]
        for _ in range(args.repeats):  # interleaved: load changes hit every FMU alike
            for fmu, out in zip(fmus, runs):
                out.append(_run(*fmu[:5], args.calls))
        for fmu in fmus:
            fmu[0].freeFMUstate(fmu[2])
            fmu[0].terminate()
            fmu[0].freeInstance()
    what = "" if args.fmu else (f" ({args.element}, {args.elements} elements, binary "
                                f"{build_fmu._binary_kind(args.binary)})")
    print(f"medians of {args.calls} calls, median [lowest, highest] of {args.repeats} runs; "
          f"load average {load_average()}")
    for path, fmu, out in zip(paths, fmus, runs):
        print(f"\n{path}{what}, state {fmu[5]} bytes\n")
        print("| call | median [ms] | lowest run [ms] | highest run [ms] | ratio to the first |")
        print("|---|---|---|---|---|")
        for key in out[0]:
            values = [r[key] * 1e3 for r in out]
            first = statistics.median(r[key] * 1e3 for r in runs[0])
            print(f"| {key} | {statistics.median(values):.3f} | {min(values):.3f} | "
                  f"{max(values):.3f} | {statistics.median(values) / first:.2f} |")


def _started(path: Path, tmp: Path) -> tuple:
    """The FMU at ``path`` initialized and stepped to the saved state: ``(fmu, outputs,
    saved, t_saved, reference outputs, serialized size)``."""
    fmu, outputs = _open(path, tmp)
    fmu.instantiate()
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    for k in range(WARM):
        fmu.doStep(currentCommunicationPoint=k * STEP, communicationStepSize=STEP)
    t_saved = WARM * STEP
    saved = fmu.getFMUstate()
    size = len(fmu.serializeFMUstate(saved))
    fmu.doStep(currentCommunicationPoint=t_saved, communicationStepSize=STEP)
    reference = fmu.getReal(outputs)
    fmu.setFMUstate(saved)
    return fmu, outputs, saved, t_saved, reference, size


if __name__ == "__main__":
    main()
