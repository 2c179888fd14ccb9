"""Static load histories: equilibria along a sequence of load factors.

Each load factor ``f_k`` scales every given load (forces, torques, gravity,
distributed load; for plates the follower pressure, edge loads and edge
moments); the equilibrium at ``f_k`` starts from the one at ``f_{k-1}``
(continuation), so a history follows one branch of a load-deflection curve
and costs a few Newton iterations per point.
"""
from dataclasses import dataclass, field

import numpy as np

from .. import progress as progress_mod
from .static import StaticResult, solve_static

__all__ = ["LoadHistory", "load_history"]


@dataclass
class LoadHistory:
    """Result of :func:`load_history`.

    Attributes
    ----------
    load_factor : ndarray, shape (n,)
        The factors solved (all of them on success) [1].
    tip : ndarray, shape (n, dim)
        Tip positions at each factor [m].
    results : list of StaticResult
        The equilibrium at each factor.
    success : bool
        Whether every factor was solved.
    message : str
        ``"converged"``, or at which factor and why the history stopped.
    """

    load_factor: np.ndarray
    tip: np.ndarray
    results: list = field(default_factory=list)
    success: bool = True
    message: str = "converged"


def _scaled(load, factor):
    """``factor`` times a load given as a dict, array or vector (None stays None)."""
    if load is None:
        return None
    if isinstance(load, dict):
        return {key: factor * np.asarray(value, dtype=float) for key, value in load.items()}
    return factor * np.asarray(load, dtype=float)


def _factors(factors) -> np.ndarray:
    try:
        f = np.asarray(factors, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"factors must be a sequence of numbers, got {factors!r}") from None
    if f.ndim != 1 or f.size == 0 or not np.all(np.isfinite(f)):
        raise ValueError(f"factors must be a non-empty 1-D sequence of finite numbers, "
                         f"got shape {f.shape}")
    return f


def load_history(model, factors, forces=None, torques=None, gravity=None, distributed=None,
                 *, pressure=None, edge_loads=None, edge_moments=None,
                 progress: bool = False, **options) -> LoadHistory:
    """Equilibria of ``model`` under the loads scaled by each of ``factors``.

    Parameters
    ----------
    model : Model
    factors : sequence of float, shape (n,)
        Load factors [1], in the order to solve them (e.g.
        ``np.linspace(0, 1, 11)``).
    forces, torques, gravity, distributed
        The loads at factor 1, as for :func:`~ancf_model.solve_static`:
        forces [N], torques [N m], gravity [m/s^2], distributed [N/m].
    pressure, edge_loads, edge_moments
        Plates, at factor 1, as for :func:`~ancf_model.solve_static`: the
        follower pressure [Pa], ``{edge: (fx, fy, fz)}`` [N/m] and ``{edge: m}``
        [N]; each scaled by the factor like the loads above.
    progress : bool
        Show a progress bar of the factors (default False; needs tqdm, the extra
        ``progress``); it does not change the result.
    **options
        Passed to :func:`~ancf_model.solve_static` (``n_increments``,
        ``max_iter``, ``tol``, ``max_cuts``, ``t``).

    Returns
    -------
    LoadHistory
        On failure ``success`` is False, ``message`` names the factor and the
        arrays end at the last equilibrium found; never raises for numerical
        failure.
    """
    f = _factors(factors)
    if "q_start" in options:
        raise ValueError("load_history continues from each equilibrium; q_start is not "
                         "an option")
    results: list[StaticResult] = []
    q, message = None, "converged"
    with progress_mod.bar(progress, f.size, "load history", "load step") as shown:
        for factor in f:
            st = solve_static(model, _scaled(forces, factor), _scaled(torques, factor),
                              _scaled(gravity, factor), _scaled(distributed, factor),
                              pressure=_scaled(pressure, factor),
                              edge_loads=_scaled(edge_loads, factor),
                              edge_moments=_scaled(edge_moments, factor),
                              q_start=q, **options)
            if not st.success:
                message = f"stopped at load factor {factor:.6g}: {st.message}"
                break
            results.append(st)
            q = st.q
            shown.update()
    tips = np.array([st.tip for st in results]).reshape(len(results), model.dim)
    return LoadHistory(f[:len(results)].copy(), tips, results, len(results) == f.size,
                       message)
