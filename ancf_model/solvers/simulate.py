"""Convenience driver: run a :class:`GeneralizedAlpha` over a time grid."""
import math
import time
from dataclasses import dataclass, field

import numpy as np

from .. import progress as progress_mod
from ..postprocess import energies
from ..validation import count, positive
from .dynamics import GeneralizedAlpha


@dataclass
class SimulationResult:
    """Result of :func:`simulate`.

    Attributes
    ----------
    t : ndarray, shape (n_t,)
        Output times [s].
    tip : ndarray, shape (n_t, dim)
        Positions of the tip [m] (:meth:`ancf_model.Model.tip_point`).
    positions : ndarray, shape (n_t, n_nodes, dim)
        Nodal positions [m].
    energy : ndarray, shape (n_t,)
        Conserved total: kinetic + strain + gravity potential - work of
        the other external loads and of moving (prescribed) supports [J].
    energies : dict of ndarray (n_t,)
        ``"kinetic"``, ``"strain"``, ``"potential"``, ``"work"`` [J].
    q, v : ndarray, shape (n_t, n_dof)
        Coordinates and velocities at the output times.
    success : bool
    message : str
    stats : dict
        ``wall_time`` of the time loop (the steps and keeping the states; the
        energies are evaluated after it) [s], ``n_steps``, ``n_newton``,
        ``n_factorizations``, ``n_rejected``; ``path`` (``"numba"``: the compiled loop of
        :mod:`ancf_model.jit`, or ``"numpy"``) and ``jit_reason`` (why not the compiled
        loop, "" when it ran).
    """

    t: np.ndarray
    tip: np.ndarray
    positions: np.ndarray
    energy: np.ndarray
    energies: dict
    q: np.ndarray
    v: np.ndarray
    success: bool
    message: str
    stats: dict = field(default_factory=dict)


def _grid(t_end, dt):
    t_end, dt = positive("t_end", t_end, "s"), positive("dt", dt, "s")
    n = max(1, math.ceil(t_end / dt * (1.0 - 1e-12)))
    return np.minimum(np.arange(n + 1) * dt, t_end)[:n + 1].copy(), n


def simulate(model, t_end: float, dt: float, gravity=None, forces=None, torques=None,
             distributed=None, rho_inf: float = 1.0, q0=None, v0=None,
             save_every: int = 1, progress: bool = False, **options) -> SimulationResult:
    """Simulate the beam from rest (or ``q0``, ``v0``) to ``t_end``.

    Parameters
    ----------
    model : Model
    t_end : float
        End time [s], > 0.
    dt : float
        Time step [s], > 0; the last step is shortened to land on ``t_end``.
    gravity, forces, torques, distributed
        Loads (see :class:`~ancf_model.loads.Loading`); ``forces(t)`` and
        ``torques(t)`` may be callables.
    rho_inf : float
        Generalized-alpha spectral radius at infinite frequency [1], in [0, 1];
        default 1 (no numerical dissipation).
    q0, v0 : ndarray, shape (n_dof,), optional
        Initial coordinates [m, 1] (default: the reference) and velocities
        [m/s, 1/s] (default 0), as for :class:`GeneralizedAlpha`.
    save_every : int
        Store every ``save_every``-th step (default 1; the last step is always
        stored).
    progress : bool
        Show a progress bar of the steps on stderr (default False; needs tqdm, the
        extra ``progress``); it does not change the result.
    **options
        Passed to :class:`GeneralizedAlpha` (``newton_tol``, ``max_iter``,
        ``max_halvings``, ``jit``, and for plates ``pressure`` [Pa], ``edge_loads`` [N/m]).

    Returns
    -------
    SimulationResult
        On numerical failure ``success`` is False, ``message`` says why and
        the arrays end at the last successful output time.
    """
    times, n = _grid(t_end, dt)
    save_every = count("save_every", save_every, 1)
    integ = GeneralizedAlpha(model, h_max=dt * (1.0 + 1e-9), rho_inf=rho_inf, gravity=gravity,
                             forces=forces, torques=torques, distributed=distributed,
                             q0=q0, v0=v0, **options)
    keep = np.zeros(n, dtype=bool)
    keep[save_every - 1::save_every] = keep[-1] = True
    s = integ.state
    rec = [(s.t, s.q.copy(), s.v.copy(), integ.work)]
    chunk = save_every * max(1, math.ceil(CHUNK_STEPS / save_every))
    message, start, k = "finished", time.perf_counter(), 0
    with progress_mod.bar(progress, n, "simulate", "step") as shown:
        while k < n:
            k_end = min(n, k + chunk)
            done, kept = integ.step_to_each(times[k + 1:k_end + 1], keep[k:k_end])
            rec += kept
            k += done
            shown.update(done)
            if k < k_end:
                message = integ.message
                break
    wall = time.perf_counter() - start
    return _result(model, rec, integ.status == "running", message, wall, integ)


#: steps per call of GeneralizedAlpha.step_to_each (a whole number of outputs): the
#: progress bar's granularity; one compiled call each on the compiled path
CHUNK_STEPS = 256


def _result(model, rec, success, message, wall, integ):
    """The result of the kept ``(t, q, v, work)``: energies evaluated after the loop."""
    t = np.array([r[0] for r in rec])
    q = np.array([r[1] for r in rec])
    v = np.array([r[2] for r in rec])
    parts = [energies(model, integ.loading, qk, vk) for qk, vk in zip(q, v)]
    en = {k: np.array([p[k] for p in parts]) for k in ("kinetic", "strain", "potential")}
    en["work"] = np.array([r[3] for r in rec])
    pos = q.reshape(len(rec), model.n_nodes, -1, model.dim)[:, :, 0]
    total = en["kinetic"] + en["strain"] + en["potential"] - en["work"]
    stats = {"wall_time": wall, "n_steps": integ.n_steps, "n_newton": integ.n_newton,
             "n_factorizations": integ.n_factorizations, "n_rejected": integ.n_rejected,
             "path": integ.path, "jit_reason": integ.jit_reason}
    return SimulationResult(t, model.tip_point(q), pos.copy(), total, en, q, v,
                            success, message, stats)
