"""Figures of ``ancf static``: shapes at the load steps and the load-deflection curve."""
from __future__ import annotations

import numpy as np


def pictures(args, model, hist, loads, mattiasson: bool) -> None:
    """Write ``--plot`` and ``--load-deflection`` (matplotlib, the extra ``plot``)."""
    from ancf_model import plotting
    from matplotlib import colormaps
    from .simulate import say
    if args.plot is not None:
        plate = getattr(model.mesh, "sizes", None) is not None
        draw, body = (plotting.plot_plate, "plate") if plate else (plotting.plot_shape, "beam")
        ax = plotting.new_axes(model.dim, figsize=(6.5, 4.5))
        colors = colormaps["viridis"](np.linspace(0.0, 0.85, len(hist.results)))
        for color, factor, st in zip(colors, hist.load_factor, hist.results):
            draw(model, st.q, ax, label=f"load factor {factor:.2g}", color=color,
                 title=f"{model.element.name} {body}, {model.n_elements} elements: "
                       "shapes at the load steps")
        if plate:
            _plate_view(ax, model, hist)
        ax.figure.savefig(args.plot, dpi=110)
        say(f"wrote {args.plot}")
    if args.load_deflection is not None:
        ax = _curve(model, hist, loads, mattiasson)
        ax.figure.savefig(args.load_deflection, dpi=110)
        say(f"wrote {args.load_deflection}")


def _plate_view(ax, model, hist) -> None:
    """A low view; y ticks at the edges only and one z tick, at the largest deflection:
    the equal scales make those ranges thin and more tick labels would overlap."""
    z = np.concatenate([st.positions[:, 2] for st in hist.results])
    extreme = float(z[np.argmax(np.abs(z))]) if z.size else 0.0
    ax.view_init(elev=18, azim=-60)
    y = model.mesh.positions[:, 1]
    ax.set_yticks([float(y.min()), float(y.max())])
    if extreme != 0.0:
        ax.set_zticks([extreme])
        ax.set_zticklabels([f"{extreme:.3g}"])
    ax.xaxis.labelpad = 10


def _curve(model, hist, loads, mattiasson: bool):
    """Tip displacements against the load; Mattiasson's points for his case."""
    from ancf_model import plotting
    from ancf_model.references import MATTIASSON_1981
    rest = model.tip_point(model.q0)
    if mattiasson:
        force = next(iter(loads["forces"].values()))
        lam = hist.load_factor * -force[1] * model.length**2 / model.EI
        u = (rest[0] - hist.tip[:, 0]) / model.length
        v = (rest[1] - hist.tip[:, 1]) / model.length
        ref = MATTIASSON_1981[MATTIASSON_1981[:, 0] <= lam.max() * (1 + 1e-9)]
        return plotting.plot_load_deflection(
            lam, np.column_stack((u, v)), (ref[:, 0], ref[:, 1:3]),
            labels=["u/L, shortening", "v/L, deflection"],
            load_label="load λ = P L²/(E I) [1]",
            deflection_label="tip displacement / L [1]",
            reference_label="Mattiasson (1981), elastica",
            title=f"Cantilever under a tip force, {model.n_elements} elements")
    disp = hist.tip - rest
    return plotting.plot_load_deflection(
        hist.load_factor, disp, labels=[f"tip {a}-displacement" for a in "xyz"[:model.dim]],
        load_label="load factor [1]", deflection_label="tip displacement [m]",
        title=f"Tip displacement against the load, {model.n_elements} elements")
