"""Shared by the gallery scripts: the ``--output`` folder, figures and tables.

Every gallery script writes its figure and data into ``--output DIR``
(default ``dist/gallery`` of the repository, never the current folder), runs
the full case by default and takes options for a smaller, faster one (which
its test in ``tests/test_gallery.py`` uses).
"""
import argparse
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
DEFAULT_OUTPUT = ROOT / "dist" / "gallery"


def parser(doc: str) -> argparse.ArgumentParser:
    """An argument parser with the script's first docstring line and ``--output``."""
    p = argparse.ArgumentParser(description=doc.strip().splitlines()[0],
                                formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    p.add_argument("--output", type=Path, default=DEFAULT_OUTPUT, metavar="DIR",
                   help="folder for the figure and the data (made if missing)")
    return p


def save_figure(fig, output, name: str, dpi: int = 90) -> Path:
    """Save ``fig`` as ``output/name`` (folder made if missing); returns the path."""
    path = Path(output) / name
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=dpi)
    print(f"wrote {path}")
    return path


def save_table(output, name: str, columns: dict) -> Path:
    """Write ``columns`` (name -> (n,) array) as CSV ``output/name``; returns the path."""
    path = Path(output) / name
    path.parent.mkdir(parents=True, exist_ok=True)
    data = np.column_stack([np.asarray(c, dtype=float) for c in columns.values()])
    np.savetxt(path, data, delimiter=",", header=",".join(columns), comments="",
               fmt="%.12g")
    print(f"wrote {path}")
    return path


def figure(n_panels: int, *, width: float = 5.2, height: float = 4.4, dims=None):
    """A matplotlib Figure with ``n_panels`` axes side by side (3D where ``dims`` says 3)."""
    from matplotlib.figure import Figure
    fig = Figure(figsize=(width * n_panels, height), layout="constrained")
    dims = dims or [2] * n_panels
    axes = [fig.add_subplot(1, n_panels, i + 1, projection="3d" if d == 3 else None)
            for i, d in enumerate(dims)]
    return fig, axes


def sze_strip(length: float, nx: int):
    """The plate strip of Sze, Liu & Lo (2004): b = 1, h = 0.1, E = 1.2e6, nu = 0, clamped.

    ``nx`` x 2 ``plate48`` elements (``ny = 2`` puts a node at the free edge's
    centre, the ``"tip"``); SI units (m, Pa), density 1 kg/m^3.
    """
    import ancf_model as am
    return am.rectangular_plate("plate48", length=length, width=1.0, thickness=0.1, nx=nx,
                                ny=2, youngs_modulus=1.2e6, poisson_ratio=0.0, density=1.0,
                                supports={"left": "clamped"})


def draw_plates(ax, model, results, labels, n_shown: int = 5, azim: float = -75.0):
    """Up to ``n_shown`` of the equilibria ``results`` as wireframes, labelled, in ``ax``."""
    from matplotlib import colormaps
    from ancf_model import plotting
    picks = np.unique(np.linspace(0, len(results) - 1, n_shown).round().astype(int))
    colors = colormaps["viridis"](np.linspace(0.0, 0.9, picks.size))
    for color, k in zip(colors, picks):
        plotting.plot_plate(model, results[k].q, ax, color=color, label=labels[k],
                            title="Deformed strip (element edges)")
    ax.view_init(elev=18, azim=azim)
    # the strip's width is seen nearly edge-on: one tick (its far edge) keeps the tick
    # labels apart, and the axis labels clear of them
    ax.set_yticks([float(np.ptp(model.mesh.positions[:, 1]))])
    ax.xaxis.labelpad = 10
    ax.legend(fontsize="x-small", loc="upper right")
