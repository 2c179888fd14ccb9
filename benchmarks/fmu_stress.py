"""Stress figures of the FMU as a hostile or careless host sees it (README, "Behaviour").

For the native binary and PythonFMU 0.7's (``--binary``), each in a fresh interpreter
driving the default FMU with fmpy's ``FMU2Slave``:

* instantiate/free cycles, each on a fresh extraction (fmpy's default): growth of the
  resident set, mapped copies of the binary, ``sys.path`` entries;
* refused states: how long fmi2DeSerializeFMUstate + fmi2SetFMUstate take to refuse
  malformed and oversized blobs (medians of ``--repeat`` runs);
* bounded calls: how long doSteps that would never return take to be refused.

Usage: ``python benchmarks/fmu_stress.py [--cycles 200] [--repeat 5]``
"""
from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
from pathlib import Path

import build_fmu

RUN = r"""
import gc, json, os, shutil, statistics, sys, time
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave
from fmpy.fmi1 import FMICallException
path, cycles, repeat = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
md = read_model_description(path)
vr = {v.name: v.valueReference for v in md.modelVariables}
def make(name):
    s = FMU2Slave(guid=md.guid, unzipDirectory=extract(path),
                  modelIdentifier=md.coSimulation.modelIdentifier, instanceName=name)
    s.instantiate(loggingOn=False, callbacks=None)
    return s
def status(call, *args):
    try:
        call(*args)
        return 0
    except FMICallException as exc:
        return int(exc.status)
def rss():
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE")
def mapped():
    with open("/proc/self/maps") as f:
        return sum(line.rstrip().endswith(md.coSimulation.modelIdentifier + ".so")
                   for line in f)
def cycle(k):
    s = make(f"c{k}"); s.setupExperiment(startTime=0.0); s.enterInitializationMode()
    s.exitInitializationMode(); s.doStep(0.0, 1e-3); s.terminate(); s.freeInstance()
    shutil.rmtree(s.unzipDirectory, ignore_errors=True)
for k in range(20):
    cycle(k)
gc.collect(); r0, p0, t0 = rss(), len(sys.path), time.perf_counter()
for k in range(cycles):
    cycle(k)
gc.collect()
out = {"growth_MB": (rss() - r0) / 2**20, "mapped": mapped(),
       "path_growth": len(sys.path) - p0, "ms_per_cycle": (time.perf_counter() - t0) / cycles * 1e3}
s = make("states"); s.setupExperiment(startTime=0.0); s.enterInitializationMode()
s.exitInitializationMode(); s.doStep(0.0, 1e-3)
good = bytes(s.serializeFMUstate(s.getFMUstate()))
blobs = {"garbage": b"\x00garbage", "truncated": good[: len(good) // 2],
         "unknown key": good.replace(b'"n_rejected":', b'"x":1,"n_rejected":'),
         "h_max 1e-12": good.replace(b'"h_max":0.0001', b'"h_max":1e-12'),
         "16.8 MB of brackets": b"[" * 8_400_000 + b"]" * 8_400_000,
         "64 MiB": b" " * 2**26}
refusals = {}
for name, data in blobs.items():
    times, codes = [], set()
    for _ in range(repeat):
        start = time.perf_counter()
        code = status(s.deSerializeFMUstate, data)
        if code == 0:
            code = status(s.setFMUstate, s.deSerializeFMUstate(data))
        times.append(time.perf_counter() - start); codes.add(code)
    refusals[name] = [statistics.median(times) * 1e3, sorted(codes)]
out["refusals"] = refusals
bounded = {}
for name, (t, dt) in {"dt = 1e6 s": (1e-3, 1e6), "dt = 1e-300 s": (1e-3, 1e-300)}.items():
    start = time.perf_counter()
    code = status(s.doStep, t, dt)
    bounded[name] = [(time.perf_counter() - start) * 1e3, code]
out["bounded"] = bounded
print("@@" + json.dumps(out))
"""


def measure(binary: str, cycles: int, repeat: int) -> dict:
    """Build the default FMU with ``binary`` and run :data:`RUN` in a fresh interpreter."""
    with tempfile.TemporaryDirectory() as tmp:
        fmu = build_fmu.build(output=tmp, binary=binary)
        proc = subprocess.run([sys.executable, "-I", "-c", RUN, str(fmu), str(cycles),
                               str(repeat)], capture_output=True, text=True, cwd=tmp,
                              timeout=3600)
    lines = [ln for ln in proc.stdout.splitlines() if ln.startswith("@@")]
    if proc.returncode != 0 or not lines:
        raise RuntimeError(f"{binary}: exit {proc.returncode}\n{proc.stderr[-3000:]}")
    return json.loads(lines[0][2:])


def main(argv=None) -> None:
    """Print the stress figures for both binaries."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--cycles", type=int, default=200)
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--binary", choices=("native", "pythonfmu", "both"), default="both")
    args = parser.parse_args(argv)
    binaries = ("native", "pythonfmu") if args.binary == "both" else (args.binary,)
    for binary in binaries:
        r = measure(binary, args.cycles, args.repeat)
        print(f"== {binary} binary")
        print(f"{args.cycles} instantiate/free cycles (fresh extraction each): "
              f"RSS +{r['growth_MB']:.1f} MB, {r['mapped']} mapped copies of the binary "
              f"left, sys.path +{r['path_growth']}, {r['ms_per_cycle']:.1f} ms per cycle")
        for name, (ms, codes) in r["refusals"].items():
            print(f"  state {name:>20}: refused in {ms:8.2f} ms (median of {args.repeat}), "
                  f"status {codes}")
        for name, (ms, code) in r["bounded"].items():
            print(f"  doStep {name:>14}: returned in {ms:8.2f} ms, status {code}")


if __name__ == "__main__":
    main()
