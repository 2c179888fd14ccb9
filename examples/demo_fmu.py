"""Main demo: build the default FMU and simulate it with fmpy.

Builds ``dist/AncfBeam2D.fmu`` (the very flexible pendulum of Berzeri &
Shabana 2000, 8 elements, pinned at the origin, released horizontally),
simulates 1 s with a 1 ms communication step, prints tip positions and
writes ``dist/demo_pendulum.png``: the deformed pendulum at labelled times
(the FMU's nodal outputs), the tip path and the energy balance.

Run from the repository root: ``python examples/demo_fmu.py``.
"""
import argparse
from pathlib import Path

import numpy as np
from fmpy import simulate_fmu

from build_fmu import build

ROOT = Path(__file__).resolve().parents[1]


def run(output: Path, stop_time: float = 1.0, plot: bool = True):
    """Build, simulate and report; returns the fmpy result array."""
    fmu = build(element="beam2d", n_elements=8, output=output)
    print(f"built {fmu}")
    nodes = [f"node[{i}].{a}" for i in range(1, 10) for a in "xy"]
    result = simulate_fmu(str(fmu), stop_time=stop_time, output_interval=1e-3,
                          output=["tip.x", "tip.y", "energy.kinetic", "energy.strain",
                                  "energy.potential"] + nodes)
    print("   t [s]   tip.x [m]   tip.y [m]")
    for t in np.arange(0.0, stop_time + 1e-9, 0.1):
        row = result[np.argmin(np.abs(result["time"] - t))]
        print(f"{row['time']:8.3f} {row['tip.x']:11.5f} {row['tip.y']:11.5f}")
    total = result["energy.kinetic"] + result["energy.strain"] + result["energy.potential"]
    print(f"energy drift max |E - E0| = {np.max(np.abs(total - total[0])):.3e} J "
          f"(peak kinetic {np.max(result['energy.kinetic']):.3f} J)")
    if plot:
        _plot(result, output / "demo_pendulum.png", stop_time)
    return result


def _plot(result, path: Path, stop_time: float) -> None:
    """The overview figure of :func:`ancf_model.plotting.plot_simulation`."""
    from ancf_model import plotting
    from fmu_src.cli.simulate import trajectory
    times = np.linspace(0.0, stop_time, 6)
    fig = plotting.plot_simulation(trajectory(result, 2), times=times,
                                   title="Very flexible pendulum: AncfBeam2D FMU run by fmpy "
                                         "(nodal outputs)")
    fig.savefig(path, dpi=80)
    print(f"wrote {path}")


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--output", type=Path, default=ROOT / "dist")
    parser.add_argument("--stop-time", type=float, default=1.0)
    args = parser.parse_args(argv)
    run(args.output, args.stop_time)


if __name__ == "__main__":
    main()
