"""Animations of a beam's motion: GIF (Pillow) or MP4 (ffmpeg).

Needs the optional extra ``plot`` (matplotlib and Pillow); MP4 also needs an
``ffmpeg`` executable on ``PATH`` (matplotlib's ``FFMpegWriter``).  Frames
are written one by one with the writer's ``saving`` context, without pyplot.
"""
from pathlib import Path

import numpy as np

from .plotting import new_axes, require_matplotlib, shape_points, snapshot_indices

__all__ = ["animate"]


def _writer(path: Path, fps: float):
    """The matplotlib movie writer for ``path``'s extension."""
    from matplotlib import animation
    suffix = path.suffix.lower()
    if suffix == ".gif":
        try:
            import PIL  # noqa: F401  (PillowWriter's dependency)
        except ImportError as exc:
            raise ImportError("GIF animations need Pillow: pip install \"ancf-fmu[plot]\" "
                              "(or pip install Pillow)") from exc
        return animation.PillowWriter(fps=fps)
    if suffix == ".mp4":
        if not animation.FFMpegWriter.isAvailable():
            raise RuntimeError(f"cannot write {str(path)!r}: MP4 needs the ffmpeg program on "
                               "PATH; write a .gif instead")
        return animation.FFMpegWriter(fps=fps)
    raise ValueError(f"path must end in .gif or .mp4, got {str(path)!r}")


def _limits(result, idx, model):
    """Common axis limits [m] over all frames, with a 5 % margin."""
    points = np.vstack([shape_points(result, k, model)[0] for k in idx])
    lo, hi = np.nanmin(points, axis=0), np.nanmax(points, axis=0)
    pad = 0.05 * max(float(np.max(hi - lo)), 1e-12)
    return lo - pad, hi + pad


def _frame_axes(result, idx, model, dim):
    """Axes with fixed limits and labels, and the (empty) curve and node lines."""
    ax = new_axes(dim)
    lo, hi = _limits(result, idx, model)
    extra = [[]] if dim == 3 else []
    curve, = ax.plot([], [], *extra, color="C0", lw=2.0)
    nodes, = ax.plot([], [], *extra, "o", color="C0", ms=3.0)
    for setter, a, b in zip((ax.set_xlim, ax.set_ylim, getattr(ax, "set_zlim", None)), lo, hi):
        setter(a, b)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    if dim == 3:
        ax.set_zlabel("z [m]")
    ax.set_aspect("equal", adjustable="box")
    return ax, curve, nodes


def animate(result, path, model=None, *, fps: float = 20.0, max_frames: int = 100,
            dpi: int = 80, title="Beam motion") -> int:
    """Write an animation of the deformed beam, one frame per chosen output time.

    Parameters
    ----------
    result : SimulationResult or similar
        Anything with ``t`` (n_t,) [s] and ``positions`` (n_t, n_nodes, dim)
        [m] (and ``q`` for Hermite curves, see :mod:`ancf_model.plotting`).
    path : str or Path
        ``*.gif`` (Pillow) or ``*.mp4`` (ffmpeg).
    model : Model, optional
        Draw Hermite curves between the nodes (needs ``result.q``).
    fps : float
        Frames per second of the file [1/s], > 0.
    max_frames : int
        At most this many frames (>= 1), evenly spread over the outputs; fewer
        when the result has fewer outputs.
    dpi : int
        Resolution [dots per inch] of the 5.5 x 4.5 inch frames.
    title : str
        Title above the time of each frame.

    Returns
    -------
    int
        Number of frames written.
    """
    require_matplotlib()
    path = Path(path)
    if not fps > 0:
        raise ValueError(f"fps must be > 0 [1/s], got {fps!r}")
    if isinstance(max_frames, bool) or int(max_frames) != max_frames or max_frames < 1:
        raise ValueError(f"max_frames must be an integer >= 1, got {max_frames!r}")
    writer = _writer(path, fps)
    idx = snapshot_indices(result.t, n_snapshots=min(int(max_frames), len(result.t)))
    dim = np.asarray(result.positions).shape[-1]
    ax, curve, nodes = _frame_axes(result, idx, model, dim)
    with writer.saving(ax.figure, str(path), dpi):
        for k in idx:
            c, n = shape_points(result, k, model)
            for line, data in ((curve, c), (nodes, n)):
                line.set_data(data[:, 0], data[:, 1])
                if dim == 3:
                    line.set_3d_properties(data[:, 2])
            ax.set_title(f"{title}, t = {result.t[k]:.3f} s")
            writer.grab_frame()
    return int(idx.size)
