"""Main demo: build the default FMU and simulate it with fmpy.

Builds ``dist/AncfBeam2D.fmu`` (the very flexible pendulum of Berzeri &
Shabana 2000, 8 elements, pinned at the origin, released horizontally),
simulates 1 s with a 1 ms communication step, prints tip positions and
writes the tip trajectory plot ``dist/tip_trajectory.png``.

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
    result = simulate_fmu(str(fmu), stop_time=stop_time, output_interval=1e-3,
                          output=["tip.x", "tip.y", "energy.kinetic", "energy.strain",
                                  "energy.potential"])
    print("   t [s]   tip.x [m]   tip.y [m]")
    for t in np.arange(0.0, stop_time + 1e-9, 0.1):
        row = result[np.argmin(np.abs(result["time"] - t))]
        print(f"{row['time']:8.3f} {row['tip.x']:11.5f} {row['tip.y']:11.5f}")
    total = result["energy.kinetic"] + result["energy.strain"] + result["energy.potential"]
    print(f"energy drift max |E - E0| = {np.max(np.abs(total - total[0])):.3e} J "
          f"(peak kinetic {np.max(result['energy.kinetic']):.3f} J)")
    if plot:
        _plot(result, output / "tip_trajectory.png")
    return result


def _plot(result, path: Path) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(5, 4.5))
    ax.plot(result["tip.x"], result["tip.y"], lw=1.2)
    ax.plot([0.0], [0.0], "ko", label="pin")
    ax.set_aspect("equal")
    ax.set_xlabel("tip x [m]")
    ax.set_ylabel("tip y [m]")
    ax.set_title("Very flexible pendulum, AncfBeam2D FMU (fmpy)")
    ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    print(f"wrote {path}")


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--output", type=Path, default=ROOT / "dist")
    parser.add_argument("--stop-time", type=float, default=1.0)
    args = parser.parse_args(argv)
    run(args.output, args.stop_time)


if __name__ == "__main__":
    main()
