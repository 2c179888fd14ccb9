"""A cart carrying a flexible pendulum: one SSP package, several masters, one answer.

Builds the ``Cart`` and the carried beam (``AncfBeam2DCarried``, pinned root) FMUs,
writes ``DIR/CartBeam.ssp`` (SSP 1.0: the two FMUs, their parameter values and the
connections; gravity, 2 s, communication step 1 ms), reads it back and runs it with the
project's master (Jacobi and Gauss-Seidel with constant inputs, the iterative scheme
with the trapezoidal rule), with fmpy's ``simulate_ssp``, and as the monolithic library
model (the beam with a point mass on its root that the rail holds vertically), and
writes ``DIR/cart_beam.json``: the cart position and tip position of each every 10 ms::

    {"t": [...], "monolithic": {"cart_x": [...], "tip": [[x, y], ...]},
     "jacobi": {...}, "gauss_seidel": {...}, "iterative": {...}, "fmpy_ssp": {...}}

and ``DIR/cart_beam.png`` (the cart position and the tip height against time, every run,
and each run's tip offset from the monolithic model).

    python examples/cosim_cart.py [--output DIR] [--stop-time 2.0] [--elements 8]

``DIR`` defaults to ``dist/gallery`` of the repository, as for every gallery script.
"""
from __future__ import annotations

import json
import time
from pathlib import Path

import numpy as np

from _gallery import parser, save_figure
from fmu_src.cosim import engines, read_ssp, simulate, systems, write_ssp

STEP = 1e-3        # communication step [s]
OUTPUT = 1e-2      # recording interval [s]
OBSERVED = ["cart.x", "beam.tip.x", "beam.tip.y"]
MASTERS = {"jacobi": ("jacobi", "constant"), "gauss_seidel": ("gauss_seidel", "constant"),
           "iterative": ("iterative", "extrapolated")}


def _entry(values: dict) -> dict:
    """``{"cart_x": [...], "tip": [[x, y], ...]}`` of recorded ``OBSERVED`` arrays."""
    return {"cart_x": [float(x) for x in values["cart.x"]],
            "tip": [[float(x), float(y)] for x, y in zip(values["beam.tip.x"],
                                                         values["beam.tip.y"])]}


def build(output, n_elements: int = 8, stop_time: float = 2.0) -> tuple:
    """The FMUs and ``output/CartBeam.ssp``; returns ``(spec, ssp path)``."""
    import build_fmu

    output = Path(output)
    fmus = {"Cart": build_fmu.build_companion("Cart", output),
            "AncfBeam2DCarried": build_fmu.build("beam2d", n_elements, output,
                                                 root="prescribed")}
    spec = systems.CartBeam(n_elements=n_elements, stop_time=stop_time, step_size=STEP)
    ssp = write_ssp(spec.system(fmus), output / "CartBeam.ssp", observed=OBSERVED)
    return spec, ssp


def run(output, n_elements: int = 8, stop_time: float = 2.0) -> dict:
    """Build, write, run everything, write ``output/cart_beam.json``; returns it."""
    output = Path(output)
    spec, ssp = build(output, n_elements, stop_time)
    system = read_ssp(ssp, output / "CartBeam")  # the package, as every engine sees it
    n = round(stop_time / OUTPUT)
    times = OUTPUT * np.arange(n + 1)
    result = {"t": times.tolist()}  # the format: t, then one entry per run
    started = time.perf_counter()
    result["monolithic"] = _entry(spec.monolithic(times))
    print(f"monolithic: {time.perf_counter() - started:.1f} s", flush=True)
    for key, (algorithm, inputs) in MASTERS.items():
        run_ = simulate(system, algorithm, inputs, output_interval=OUTPUT)
        if not run_.success:
            raise RuntimeError(f"{key}: {run_.message}")
        result[key] = _entry(run_.values)
        print(f"{key}: {run_.stats['wall_time']:.1f} s, {run_.stats['steps']} steps, "
              f"{run_.stats['iterations']} doStep rounds", flush=True)
    started = time.perf_counter()
    _, values = engines.run_fmpy(ssp, stop_time, STEP, OBSERVED)  # after each step
    every = round(OUTPUT / STEP)
    start = {"cart.x": result["jacobi"]["cart_x"][0],  # t = 0: the same initial state
             "beam.tip.x": result["jacobi"]["tip"][0][0],
             "beam.tip.y": result["jacobi"]["tip"][0][1]}
    result["fmpy_ssp"] = _entry({k: np.concatenate(([start[k]], v[every - 1::every]))
                                 for k, v in values.items()})
    print(f"fmpy_ssp: {time.perf_counter() - started:.1f} s", flush=True)
    tip = np.array(result["monolithic"]["tip"][-1])
    for key in (*MASTERS, "fmpy_ssp"):
        off = np.array(result[key]["tip"][-1]) - tip
        print(f"{key:>12}: tip at {stop_time:g} s off the monolithic by "
              f"{np.hypot(*off):.2e} m, cart by "
              f"{abs(result[key]['cart_x'][-1] - result['monolithic']['cart_x'][-1]):.2e} m")
    (output / "cart_beam.json").write_text(json.dumps(result), encoding="utf-8")
    figure(result, output, n_elements)
    return result


def figure(result: dict, output, n_elements: int):
    """``output/cart_beam.png``: cart position, tip height and tip offset of every run."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t = np.array(result["t"])
    mono = np.array(result["monolithic"]["tip"])
    fig, axes = plt.subplots(1, 3, figsize=(12.0, 3.8), constrained_layout=True)
    for i, key in enumerate(("monolithic", *MASTERS, "fmpy_ssp")):
        tip, style = np.array(result[key]["tip"]), "-" if key == "monolithic" else "--"
        look = dict(color=f"C{i}", label=key.replace("_", " "))  # one colour per run
        axes[0].plot(t, result[key]["cart_x"], style, **look)
        axes[1].plot(t, tip[:, 1], style, **look)
        if key != "monolithic":
            axes[2].semilogy(t[1:], np.hypot(*(tip - mono)[1:].T), **look)
    for ax, title, ylabel in zip(axes, ("Cart position", "Tip height",
                                        "Tip offset from the monolithic model"),
                                 ("cart x [m]", "tip y [m]", "|tip - tip_mono| [m]")):
        ax.set(xlabel="t [s]", ylabel=ylabel, title=title)
        ax.grid(True, alpha=0.3)
    axes[0].legend(fontsize=8)
    fig.suptitle(f"Cart carrying a flexible pendulum ({n_elements} beam2d elements), "
                 f"communication step {STEP * 1e3:g} ms")
    save_figure(fig, output, "cart_beam.png", dpi=80)
    plt.close(fig)


def main(argv=None) -> None:
    p = parser(__doc__)
    p.add_argument("--stop-time", type=float, default=2.0, help="end [s] (a "
                   "multiple of 10 ms)")
    p.add_argument("--elements", type=int, default=8, help="beam elements")
    args = p.parse_args(argv)
    run(args.output, args.elements, args.stop_time)


if __name__ == "__main__":
    main()
