"""Co-simulation overhead: the cart + carried beam, 2 s, 1 ms steps, in every master.

Builds ``Cart`` and ``AncfBeam2DCarried`` (8 elements), writes ``CartBeam.ssp``
(``fmu_src.cosim.systems.CartBeam``) and times, each in a fresh interpreter and
``--repeats`` times (medians printed):

* the monolithic library model (``CartBeam.monolithic``: one ``GeneralizedAlpha`` run);
* the project's master (``fmu_src.cosim.simulate``) with each scheme;
* fmpy's ``simulate_ssp``, libcosim (``CosimExecution.from_ssp_file``) and Ecos
  (``EcosSimulation(ssp_path=...)``), all on the same package;

each from loading the package (or building the library model) to the last step, the
modules imported, with the ratio to the monolithic run; an engine that cannot run the
package is reported with the reason it gave.  Then the cost of one rollback,
``fmi2GetFMUstate`` (freeing the state saved before) + ``fmi2SetFMUstate`` of the beam
and of the cart (medians of 200), against one ``fmi2DoStep`` of 1 ms.

    python benchmarks/cosim.py [--repeats 3] [--stop-time 2.0] [--elements 8]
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

RUN = r"""
import json, sys, time
from pathlib import Path
args = json.loads(sys.argv[1])
import numpy as np
from fmu_src.cosim import engines, read_ssp, simulate, systems
names = ["cart.x", "beam.tip.x", "beam.tip.y"]
started = time.perf_counter()
what = args["what"]
if what == "monolithic":
    spec = systems.CartBeam(n_elements=args["n"], stop_time=args["stop"])
    spec.monolithic(0.01 * np.arange(round(args["stop"] / 0.01) + 1))
    extra = {}
elif what.startswith("master:"):
    system = read_ssp(args["ssp"], Path(args["tmp"]) / "x")
    algorithm, inputs = what.split(":")[1].split("/")
    r = simulate(system.replace(stop_time=args["stop"]), algorithm, inputs,
                 output_interval=0.01)
    assert r.success, r.message
    extra = {"doStep rounds": r.stats["iterations"], "steps": r.stats["steps"]}
elif what == "fmpy":
    engines.run_fmpy(args["ssp"], args["stop"], 1e-3, names)
    extra = {}
else:
    system = read_ssp(args["ssp"], Path(args["tmp"]) / "x")
    n = round(args["stop"] / 1e-3)
    if what == "libcosim":
        engines.run_libcosim(args["ssp"], system, names, n)
    else:
        engines.run_ecos(args["ssp"], 1e-3, names, n)
    extra = {}
print("@@" + json.dumps({"wall": time.perf_counter() - started, **extra}))
"""

ROLLBACK = r"""
import json, sys, time, statistics
args = json.loads(sys.argv[1])
from fmu_src.cosim.instance import FmuInstance
out = {}
for key, path, start in (("beam", args["beam"], {"support": 1}), ("cart", args["cart"], {})):
    inst = FmuInstance(path, key)
    inst.initialize(start, 0.0, 10.0)
    for k in range(20):
        inst.do_step(k * 1e-3, 1e-3)
    get, put, step = [], [], []
    for k in range(200):
        t0 = time.perf_counter(); inst.save(); t1 = time.perf_counter()
        inst.restore(); t2 = time.perf_counter()
        get.append(t1 - t0); put.append(t2 - t1)
    for k in range(20, 70):
        t0 = time.perf_counter(); inst.do_step(k * 1e-3, 1e-3); step.append(time.perf_counter() - t0)
    out[key] = {"get": statistics.median(get), "set": statistics.median(put),
                "doStep": statistics.median(step),
                "bytes": len(bytes(inst.slave.serializeFMUstate(inst._state)))}
    inst.free()
print("@@" + json.dumps(out))
"""

CASES = ["monolithic", "master:jacobi/constant", "master:gauss_seidel/constant",
         "master:jacobi/extrapolated", "master:gauss_seidel/extrapolated",
         "master:iterative/extrapolated", "fmpy", "libcosim", "ecos"]
ENGINES = ("fmpy", "libcosim", "ecos")  # may be unable to run: the reason is printed


def _python(script: str, args: dict, cwd) -> dict:
    repo = str(Path(__file__).resolve().parents[1])
    proc = subprocess.run([sys.executable, "-c", f"import sys; sys.path.insert(0, {repo!r})\n"
                           + script, json.dumps(args)], capture_output=True, text=True,
                          cwd=cwd, timeout=3600)
    lines = [ln for ln in proc.stdout.splitlines() if ln.startswith("@@")]
    if proc.returncode != 0 or not lines:
        raise RuntimeError(f"{args.get('what', 'rollback')} failed:\n{proc.stderr[-3000:]}")
    return json.loads(lines[-1][2:])


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--stop-time", type=float, default=2.0)
    parser.add_argument("--elements", type=int, default=8)
    args = parser.parse_args(argv)
    import build_fmu
    from fmu_src.cosim import systems, write_ssp

    with tempfile.TemporaryDirectory(prefix="bench_cosim_") as tmp:
        fmus = {"Cart": build_fmu.build_companion("Cart", tmp),
                "AncfBeam2DCarried": build_fmu.build("beam2d", args.elements, tmp,
                                                     root="prescribed")}
        spec = systems.CartBeam(n_elements=args.elements, stop_time=args.stop_time)
        ssp = write_ssp(spec.system(fmus), Path(tmp) / "CartBeam.ssp",
                        observed=["cart.x", "beam.tip.x", "beam.tip.y"])
        runs, failed, load = {case: [] for case in CASES}, {}, _load()
        for _ in range(args.repeats):  # interleaved: load changes hit every case alike
            for case in CASES:
                if case in failed:
                    continue
                try:
                    runs[case].append(_python(RUN, {"what": case, "ssp": str(ssp),
                                                    "tmp": tmp, "stop": args.stop_time,
                                                    "n": args.elements}, tmp))
                except RuntimeError as exc:
                    if case not in ENGINES:
                        raise
                    failed[case] = str(exc).strip().splitlines()[-1]
        mono = statistics.median(r["wall"] for r in runs["monolithic"])
        print(f"cart + carried beam ({args.elements} elements), {args.stop_time:g} s, "
              f"1 ms steps, internal step 0.1 ms; medians of {args.repeats} "
              f"(load average at the start {load}, at the end {_load()})\n")
        print("| run | wall [s] | ratio to monolithic | doStep rounds |")
        print("|---|---|---|---|")
        for case in CASES:
            if case in failed:
                print(f"| {case} | cannot run it: {failed[case]} | | |")
                continue
            wall = statistics.median(r["wall"] for r in runs[case])
            rounds = runs[case][0].get("doStep rounds", "")
            print(f"| {case} | {wall:.2f} | {wall / mono:.2f} | {rounds} |")
        out = _python(ROLLBACK, {"beam": str(fmus["AncfBeam2DCarried"]),
                                 "cart": str(fmus["Cart"])}, tmp)
        print("\n| FMU | fmi2GetFMUstate [ms] | fmi2SetFMUstate [ms] | doStep 1 ms [ms] | "
              "state [bytes] |")
        print("|---|---|---|---|---|")
        for key, r in out.items():
            print(f"| {key} | {r['get'] * 1e3:.3f} | {r['set'] * 1e3:.3f} | "
                  f"{r['doStep'] * 1e3:.3f} | {r['bytes']} |")


def _load() -> str:
    try:
        return Path("/proc/loadavg").read_text().split()[0]
    except OSError:
        return "n/a"


if __name__ == "__main__":
    started = time.perf_counter()
    main()
    print(f"\n({time.perf_counter() - started:.0f} s in all)")
