"""Figures of beams and their histories (matplotlib, the optional extra ``plot``).

matplotlib is imported inside the functions (``pip install "ancf-fmu[plot]"``),
so the package imports without it.  Every function draws into ``ax`` when one
is given (e.g. from ``matplotlib.pyplot.subplots``) and otherwise makes a new
``matplotlib.figure.Figure`` (no pyplot state: save it with ``fig.savefig``).
It returns the axes.  Every axis is labelled with its unit, every axes titled.

Results are duck-typed: anything with ``t`` (n_t,) [s], ``positions``
(n_t, n_nodes, dim) [m], ``tip`` (n_t, dim) [m] and ``energies`` (a dict of
(n_t,) arrays [J]) - a :class:`~ancf_model.SimulationResult`, or the outputs
of an FMU run.  With a ``model`` and a result that has ``q`` (n_t, n_dof)
the beam is drawn as the Hermite curve of each element
(:func:`~ancf_model.postprocess.centerline`); without, the nodes are joined
by straight lines.
"""
import numpy as np

from .postprocess import centerline

__all__ = ["plate_edges", "plot_energy", "plot_load_deflection", "plot_plate", "plot_shape",
           "plot_simulation", "plot_snapshots", "plot_tip_path", "shape_points",
           "snapshot_indices"]

EXTRA = "plot"
_AXES = ("x [m]", "y [m]", "z [m]")


def require_matplotlib():
    """Import matplotlib; an ImportError that names the extra if it is missing."""
    try:
        import matplotlib
    except ImportError as exc:
        raise ImportError("plotting needs matplotlib: pip install \"ancf-fmu[plot]\" "
                          "(or pip install matplotlib Pillow)") from exc
    return matplotlib


def new_axes(dim: int = 2, figsize=(5.5, 4.5)):
    """A new figure with one axes (3D axes for ``dim == 3``)."""
    require_matplotlib()
    from matplotlib.figure import Figure
    fig = Figure(figsize=figsize, layout="constrained")
    return fig.add_subplot(projection="3d" if dim == 3 else None)


def _space_axes(ax, dim: int) -> None:
    """Label x, y (and z) in metres and keep the scales equal."""
    ax.set_xlabel(_AXES[0])
    ax.set_ylabel(_AXES[1])
    if dim == 3:
        ax.set_zlabel(_AXES[2])
    ax.set_aspect("equal", adjustable="datalim" if dim == 2 else "box")


def shape_points(result, index: int, model=None, points_per_element: int = 8):
    """The drawn curve and the nodes of output ``index`` of a result.

    Parameters
    ----------
    result : SimulationResult
        Or any object with ``positions`` (n_t, n_nodes, dim) [m] (and ``q``).
    index : int
        Output row.
    model : Model, optional
        Draw the Hermite curve (default: straight lines between the nodes).
    points_per_element : int
        Curve intervals per element (default 8).

    Returns
    -------
    curve : ndarray, shape (n_points, dim)
        The Hermite curve [m] (with ``model`` and ``result.q``), else the
        nodal positions in node order (joined by straight lines when drawn).
    nodes : ndarray, shape (n_nodes, dim)
        Nodal positions [m].
    """
    nodes = np.asarray(result.positions[index], dtype=float)
    q = getattr(result, "q", None)
    if model is None or q is None:
        return nodes, nodes
    return centerline(model, q[index], points_per_element), nodes


def snapshot_indices(t, times=None, n_snapshots: int = 6) -> np.ndarray:
    """Output indices nearest to ``times`` [s] (default: ``n_snapshots`` evenly spread).

    ``t`` (n_t,) [s] are the output times; returns the sorted distinct indices (int array).
    """
    t = np.asarray(t, dtype=float)
    if times is None:
        times = np.linspace(t[0], t[-1], max(1, int(n_snapshots)))
    idx = [int(np.argmin(np.abs(t - ti))) for ti in np.atleast_1d(times)]
    return np.array(sorted(set(idx)), dtype=int)


def _draw(ax, curve, nodes, color, label, dim, lw=1.6):
    """One beam: the curve and its nodes."""
    ax.plot(*curve.T[:dim], color=color, lw=lw, label=label)
    ax.plot(*nodes.T[:dim], "o", color=color, ms=3.0)


def plot_shape(model, q, ax=None, *, label=None, color="C0", nodes=True,
               points_per_element: int = 8, title="Deformed shape"):
    """One configuration of a beam model: Hermite curve and nodes.

    Parameters
    ----------
    model : Model
    q : ndarray, shape (n_dof,)
        Coordinates (``StaticResult.q``, ``model.q0``, a row of ``SimulationResult.q``).
    ax : matplotlib axes, optional
    label : str, optional
        Legend entry.
    color : str
    nodes : bool
        Mark the nodes.
    points_per_element : int
        Curve intervals per element.
    title : str

    Returns
    -------
    matplotlib axes
    """
    ax = new_axes(model.dim) if ax is None else ax
    curve = centerline(model, q, points_per_element)
    pos = model.nodal(np.asarray(q, dtype=float))[0]
    ax.plot(*curve.T, color=color, lw=1.6, label=label)
    if nodes:
        ax.plot(*pos.T, "o", color=color, ms=3.0)
    _space_axes(ax, model.dim)
    ax.set_title(title)
    if label is not None:
        ax.legend(fontsize="small")
    return ax


def plate_edges(model, q, points_per_edge: int = 8) -> np.ndarray:
    """The deformed element edges of a plate, as curves.

    On a quadrilateral cell (``plate48``, ``plate36``, mapped plates) the
    position along an edge is the cubic Hermite curve of the two corners'
    ``r`` and the derivative along the edge (``r_u`` times the cell size ``a``
    on the edges along u, ``r_v`` times ``b`` along v), which is the
    elements' own interpolation there.  Triangle cells are drawn with
    straight edges between their nodes.

    Parameters
    ----------
    model : Model
        A plate model.
    q : ndarray, shape (n_dof,)
    points_per_edge : int
        Intervals per edge (>= 1).

    Returns
    -------
    ndarray, shape (n_edges, points_per_edge + 1, 3)
        Points [m]; shared edges appear once per cell that has them.
    """
    from .elements.base import hermite
    mesh = model.mesh
    sizes = getattr(mesh, "sizes", None)
    if sizes is None:
        raise ValueError(f"plate_edges needs a plate model, got a {type(mesh).__name__}")
    pos, vectors = model.nodal(np.asarray(q, dtype=float))
    conn = mesh.connectivity
    t = np.linspace(0.0, 1.0, int(points_per_edge) + 1)
    if conn.shape[1] != 4:  # triangles: straight edges
        a, b = conn, np.roll(conn, -1, axis=1)
        ends = np.stack((pos[a.ravel()], pos[b.ravel()]), axis=1)
        return ends[:, :1] + t[None, :, None] * (ends[:, 1:] - ends[:, :1])
    curves = []
    # corners counter-clockwise (0,0), (1,0), (1,1), (0,1): two edges along u, two along v
    for (i, j), axis in (((0, 1), 0), ((3, 2), 0), ((0, 3), 1), ((1, 2), 1)):
        na, nb = conn[:, i], conn[:, j]
        shape = hermite(t, sizes[:, axis], 0)                   # (n_el, n_t, 4)
        nodal = np.stack((pos[na], vectors[na, axis], pos[nb], vectors[nb, axis]), axis=1)
        curves.append(np.einsum("epi,eid->epd", shape, nodal))
    return np.concatenate(curves)


def plot_plate(model, q, ax=None, *, color="C0", label=None, points_per_edge: int = 8,
               title="Deformed plate"):
    """A plate's deformed element edges in 3D axes (a wireframe of the mesh).

    Parameters
    ----------
    model : Model
        A plate model.
    q : ndarray, shape (n_dof,)
        Coordinates (``StaticResult.q``, a row of ``SimulationResult.q``).
    ax : 3D matplotlib axes, optional
    color : str
    label : str, optional
        Legend entry.
    points_per_edge : int
        Intervals per edge.
    title : str

    Returns
    -------
    matplotlib axes
    """
    ax = new_axes(3) if ax is None else ax
    for k, curve in enumerate(plate_edges(model, q, points_per_edge)):
        ax.plot(*curve.T, color=color, lw=0.9, label=label if k == 0 else None)
    _space_axes(ax, 3)
    ax.set_title(title)
    if label is not None:
        ax.legend(fontsize="small")
    return ax


def plot_snapshots(result, model=None, times=None, n_snapshots: int = 6, ax=None, *,
                   title="Deformed shapes"):
    """Deformed shapes at several output times, each labelled ``t = ... s``.

    Parameters
    ----------
    result : SimulationResult or similar (see the module docstring)
    model : Model, optional
        For Hermite curves between the nodes (needs ``result.q``).
    times : sequence of float, optional
        Times [s] to show (the nearest outputs); default ``n_snapshots``
        evenly spread from the first to the last output.
    n_snapshots : int
    ax : matplotlib axes, optional
    title : str

    Returns
    -------
    matplotlib axes
    """
    require_matplotlib()
    from matplotlib import colormaps
    dim = np.asarray(result.positions).shape[-1]
    ax = new_axes(dim) if ax is None else ax
    idx = snapshot_indices(result.t, times, n_snapshots)
    colors = colormaps["viridis"](np.linspace(0.0, 0.85, idx.size))
    for color, k in zip(colors, idx):
        curve, nodes = shape_points(result, k, model)
        _draw(ax, curve, nodes, color, f"t = {result.t[k]:.3g} s", dim)
    _space_axes(ax, dim)
    ax.set_title(title)
    ax.legend(fontsize="small", loc="best")
    return ax


def plot_tip_path(result, ax=None, times=None, *, title="Tip trajectory"):
    """Path of the tip node, with its start and end (and ``times`` [s]) marked.

    Parameters
    ----------
    result : SimulationResult
        Needs ``t`` (n_t,) [s] and ``tip`` (n_t, dim) [m].
    ax : matplotlib axes, optional
        2D or 3D as the tip (default: new axes).
    times : sequence of float, optional
        Times [s] to mark on the path (the nearest outputs).
    title : str

    Returns
    -------
    matplotlib axes
    """
    tip = np.asarray(result.tip, dtype=float)
    dim = tip.shape[1]
    ax = new_axes(dim) if ax is None else ax
    ax.plot(*tip.T, color="C1", lw=1.2, label="tip path")
    ax.plot(*tip[:1].T, "o", color="k", ms=5, label=f"start, t = {result.t[0]:.3g} s")
    ax.plot(*tip[-1:].T, "s", color="C3", ms=5, label=f"end, t = {result.t[-1]:.3g} s")
    if times is not None:
        idx = snapshot_indices(result.t, times)
        ax.plot(*tip[idx].T, "x", color="C1", ms=6, label="snapshot times")
    _space_axes(ax, dim)
    ax.set_title(title)
    ax.legend(fontsize="small")
    return ax


def total_energy(energies: dict) -> np.ndarray:
    """``T + U + V - W`` [J] from a dict of energy histories (``work`` optional)."""
    total = energies["kinetic"] + energies["strain"] + energies["potential"]
    return total - energies["work"] if "work" in energies else total


def plot_energy(result, ax=None, *, title="Energy balance"):
    """Kinetic, strain and gravity potential energy and their conserved sum.

    ``result.energies`` needs ``"kinetic"``, ``"strain"``, ``"potential"``
    [J]; ``"work"`` (of the external loads other than gravity) is drawn and
    subtracted from the total when present.  The title gives the largest
    drift ``max |E - E(0)|``.

    Parameters
    ----------
    result : SimulationResult
        Needs ``t`` (n_t,) [s] and ``energies`` (name -> (n_t,) [J]).
    ax : matplotlib axes, optional
        Default: new axes.
    title : str

    Returns
    -------
    matplotlib axes
    """
    ax = new_axes(2) if ax is None else ax
    en = {k: np.asarray(v, dtype=float) for k, v in result.energies.items()}
    names = {"kinetic": "kinetic T", "strain": "strain U", "potential": "gravity V",
             "work": "work of loads W"}
    for key, label in names.items():
        if key in en and (key != "work" or np.any(en[key] != 0.0)):
            ax.plot(result.t, en[key], lw=1.2, label=label)
    total = total_energy(en)
    name = "T + U + V - W" if "work" in en else "T + U + V"
    ax.plot(result.t, total, "k--", lw=1.4, label=f"total {name}")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("energy [J]")
    drift = float(np.max(np.abs(total - total[0])))
    ax.set_title(f"{title} (max |E - E(0)| = {drift:.2g} J)")
    ax.legend(fontsize="small")
    return ax


def plot_load_deflection(load, deflection, reference=None, ax=None, *, labels=None,
                         load_label="load factor [1]", deflection_label="tip displacement [m]",
                         reference_label="reference", title="Load-deflection curve"):
    """Deflection against load, computed curves and reference points.

    Parameters
    ----------
    load : array_like, shape (n,)
        Load values (drawn on the vertical axis), in the unit of ``load_label``.
    deflection : array_like, shape (n,) or (n, k)
        One or ``k`` deflection measures per load, in the unit of
        ``deflection_label``.
    reference : tuple of array_like, optional
        ``(load_ref, deflection_ref)`` with ``deflection_ref`` (m,) or (m, k),
        drawn as markers in the colours of the curves.
    labels : sequence of str, optional
        Names of the ``k`` curves.
    load_label, deflection_label : str
        Axis labels; give the unit in brackets.
    reference_label, title : str

    Returns
    -------
    matplotlib axes
    """
    ax = new_axes(2) if ax is None else ax
    load = np.asarray(load, dtype=float)
    d = np.asarray(deflection, dtype=float).reshape(load.size, -1)
    labels = [None] * d.shape[1] if labels is None else list(labels)
    for j in range(d.shape[1]):
        ax.plot(d[:, j], load, "-", color=f"C{j}", lw=1.4, label=labels[j])
    if reference is not None:
        ref_load = np.asarray(reference[0], dtype=float)
        ref = np.asarray(reference[1], dtype=float).reshape(ref_load.size, -1)
        for j in range(ref.shape[1]):
            ax.plot(ref[:, j], ref_load, "o", mfc="none", color=f"C{j}",
                    label=reference_label if j == 0 else None)
    ax.set_xlabel(deflection_label)
    ax.set_ylabel(load_label)
    ax.set_title(title)
    ax.grid(alpha=0.3)
    if any(labels) or reference is not None:
        ax.legend(fontsize="small")
    return ax


def plot_simulation(result, model=None, times=None, n_snapshots: int = 6, *,
                    title="Simulation"):
    """Overview figure: snapshots, tip path and energy balance side by side.

    Parameters
    ----------
    result : SimulationResult or similar (see the module docstring)
    model : Model, optional
        For Hermite curves between the nodes.
    times : sequence of float, optional
        Snapshot times [s].
    n_snapshots : int
    title : str
        The figure's title.

    Returns
    -------
    matplotlib.figure.Figure
    """
    require_matplotlib()
    from matplotlib.figure import Figure
    dim = np.asarray(result.positions).shape[-1]
    fig = Figure(figsize=(15, 4.6), layout="constrained")
    kind = "3d" if dim == 3 else None
    axes = [fig.add_subplot(1, 3, 1, projection=kind), fig.add_subplot(1, 3, 2, projection=kind),
            fig.add_subplot(1, 3, 3)]
    idx = snapshot_indices(result.t, times, n_snapshots)
    plot_snapshots(result, model, times=np.asarray(result.t)[idx], ax=axes[0])
    plot_tip_path(result, axes[1], times=np.asarray(result.t)[idx])
    plot_energy(result, axes[2])
    fig.suptitle(title)
    return fig
