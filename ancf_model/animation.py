"""Animations of a beam's motion: GIF (Pillow) or MP4 (ffmpeg).

Needs the optional extra ``plot`` (matplotlib and Pillow); MP4 also needs an
ffmpeg program (matplotlib's ``FFMpegWriter``): ``ffmpeg`` on ``PATH``, else
the one bundled by the ``imageio-ffmpeg`` wheel (the extra ``mp4``) when it is
installed (:func:`ffmpeg_executable`).  That path is given to matplotlib for
the one animation only (``rcParams["animation.ffmpeg_path"]`` inside an
``rc_context``), never set globally.  Frames are written one by one with the
writer's ``saving`` context, without pyplot.
"""
import shutil
from contextlib import nullcontext
from pathlib import Path

import numpy as np

from .plotting import new_axes, require_matplotlib, shape_points, snapshot_indices

__all__ = ["animate", "ffmpeg_executable"]


def ffmpeg_executable():
    """The ffmpeg program an MP4 is written with, or None when there is none.

    Returns
    -------
    str or None
        ``ffmpeg`` found on ``PATH``; else the binary bundled by
        ``imageio-ffmpeg`` (``imageio_ffmpeg.get_ffmpeg_exe()``) when that
        package is installed and has one; else None.
    """
    found = shutil.which("ffmpeg")
    if found is not None:
        return found
    try:
        import imageio_ffmpeg
    except ImportError:
        return None
    try:
        return imageio_ffmpeg.get_ffmpeg_exe()
    except RuntimeError:  # installed without a binary for this platform
        return None


def _ffmpeg_context(path: Path):
    """An ``rc_context`` pointing matplotlib at :func:`ffmpeg_executable` for an MP4."""
    if path.suffix.lower() != ".mp4":
        return nullcontext()
    exe = ffmpeg_executable()
    if exe is None:
        raise RuntimeError(f"cannot write {str(path)!r}: MP4 needs the ffmpeg program, on "
                           "PATH or from pip install \"ancf-fmu[mp4]\" (imageio-ffmpeg); "
                           "write a .gif instead")
    from matplotlib import rc_context
    return rc_context({"animation.ffmpeg_path": exe})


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
    if suffix == ".mp4":  # inside _ffmpeg_context, which found the program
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
        ``*.gif`` (Pillow) or ``*.mp4`` (ffmpeg, :func:`ffmpeg_executable`;
        RuntimeError before any drawing when there is none).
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
    with _ffmpeg_context(path):
        writer = _writer(path, fps)
        idx = snapshot_indices(result.t, n_snapshots=min(int(max_frames), len(result.t)))
        ax = _frame_axes(result, idx, model, np.asarray(result.positions).shape[-1])
        _frames(writer, ax, result, idx, model, title, dpi, path)
    return int(idx.size)


def _frames(writer, axes, result, idx, model, title, dpi, path) -> None:
    """Draw and grab the frames ``idx`` into ``path``."""
    ax, curve, nodes = axes
    dim = np.asarray(result.positions).shape[-1]
    with writer.saving(ax.figure, str(path), dpi):
        for k in idx:
            c, n = shape_points(result, k, model)
            for line, data in ((curve, c), (nodes, n)):
                line.set_data(data[:, 0], data[:, 1])
                if dim == 3:
                    line.set_3d_properties(data[:, 2])
            ax.set_title(f"{title}, t = {result.t[k]:.3f} s")
            writer.grab_frame()
