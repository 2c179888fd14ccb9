"""Static equilibrium: Newton's method with line search and load stepping.

Solves ``T^T (Q_int(q) - lam Q_ext(q)) = 0`` for ``lam`` stepping from 0
to 1.  Increments adapt: a failed increment is halved (up to
``max_cuts`` times), an easy one (few iterations) doubles the next.
Each Newton step uses the analytic tangent ``K - lam dQ_ext/dq``
(torques contribute a load stiffness).  Globalisation is by the load
increments: full Newton steps converge fastest for ANCF beams (a residual
or energy line search stalls on the stiff axial terms after the first,
linear-looking step), so a step is only shortened when it leads to a
non-finite residual, and an increment is rejected when the iterations
diverge or do not converge in ``max_iter``.
"""
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
from scipy.sparse.linalg import splu

from .. import assembly
from ..loads import Loading, torque_stiffness


@dataclass
class StaticResult:
    """Result of :func:`solve_static`.

    Attributes
    ----------
    success : bool
        Whether the full load (``load_factor == 1``) was reached.
    message : str
    q : ndarray, shape (n_dof,)
        Equilibrium coordinates (the last converged ones on failure).
    positions, slopes : ndarray, shape (n_nodes, dim)
        Nodal positions [m] and slope vectors [1].
    tip : ndarray, shape (dim,)
        Position of the last node [m].
    iterations : int
        Newton iterations over all increments.
    residual : float
        Max-norm of the reduced residual at ``q`` [N, N m].
    load_factor : float
        Fraction of the load in equilibrium at ``q``.
    increments : int
        Accepted load increments.
    """

    success: bool
    message: str
    q: np.ndarray
    positions: np.ndarray
    slopes: np.ndarray
    tip: np.ndarray
    iterations: int
    residual: float
    load_factor: float
    increments: int


def _residual(model, loading, q, lam):
    ext = loading.gravity_force + loading.applied(q, loading.forces, loading.torques)
    return model.reduce(assembly.internal_force(model, q) - lam * ext)


def _tangent(model, loading, q, lam):
    ke = assembly.element_kernels(model, q, 2)[2]
    k = assembly.reduced_csr(model, ke)
    blocks = torque_stiffness(model, q, loading.torques)
    if blocks:
        rows = np.concatenate([np.repeat(i, i.size) for i, _ in blocks])
        cols = np.concatenate([np.tile(i, i.size) for i, _ in blocks])
        vals = np.concatenate([b.ravel() for _, b in blocks])
        kl = sp.csr_matrix((vals, (rows, cols)), shape=(model.n_dof, model.n_dof))
        k = k - lam * (model.Tt @ kl @ model.T)
    return k.tocsc()


def _newton(model, loading, q, lam, max_iter, tol, fscale):
    """Newton iterations at load factor ``lam``: (ok, q, iterations, residual, message)."""
    r = _residual(model, loading, q, lam)
    res = res0 = np.max(np.abs(r))
    for k in range(1, max_iter + 1):
        if not np.isfinite(res):
            return False, q, k, res, "residual is not finite"
        if res <= tol * fscale:
            return True, q, k - 1, res, "converged"
        try:
            dz = splu(_tangent(model, loading, q, lam)).solve(-r)
        except (RuntimeError, ValueError) as err:
            return False, q, k, res, f"tangent is singular ({err})"
        if not np.all(np.isfinite(dz)):
            return False, q, k, res, "Newton increment is not finite"
        step = 1.0
        for _ in range(8):
            q_new = q + step * (model.T @ dz)
            r_new = _residual(model, loading, q_new, lam)
            res_new = np.max(np.abs(r_new))
            if np.isfinite(res_new):
                break
            step *= 0.5
        if k > 5 and res_new > 1e3 * res0:
            return False, q, k, res_new, "Newton iterations diverge"
        q, r, res = q_new, r_new, res_new
        if step * np.max(np.abs(dz)) <= tol * model.length and np.isfinite(res):
            return True, q, k, res, "converged"
    return False, q, max_iter, res, f"no convergence in {max_iter} Newton iterations"


def _check_int(name, value, low):
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < low:
        raise ValueError(f"{name} must be an integer >= {low}, got {value!r}")
    return int(value)


def solve_static(model, forces=None, torques=None, gravity=None, distributed=None, *,
                 n_increments: int = 1, max_iter: int = 30, tol: float = 1e-10,
                 max_cuts: int = 30, q_start=None) -> StaticResult:
    """Static equilibrium under the given loads.

    Parameters
    ----------
    model : Model
    forces : dict or array, optional
        Nodal forces [N]: ``{node: vector}`` (0-based, -1 the tip) or an
        array (n_nodes, dim).
    torques : dict or array, optional
        Nodal torques [N m]: scalars about +z in 2D, vectors in 3D.
    gravity : sequence of float, optional
        Gravitational acceleration (dim,) [m/s^2].
    distributed : sequence of float, optional
        Load per unit reference length (dim,) [N/m].
    n_increments : int
        Initial number of equal load increments (>= 1); adapted on the way.
    max_iter : int
        Newton iterations per increment before the increment is cut.
    tol : float
        Convergence: residual <= tol * force scale, or Newton increment
        <= tol * L.
    max_cuts : int
        Increment halvings allowed before giving up.
    q_start : ndarray, optional
        Starting coordinates (default: the reference configuration).

    Returns
    -------
    StaticResult
        ``success=False`` with a message when the load cannot be carried;
        numerical failure never raises.
    """
    n_increments = _check_int("n_increments", n_increments, 1)
    max_iter = _check_int("max_iter", max_iter, 1)
    max_cuts = _check_int("max_cuts", max_cuts, 0)
    if not (np.isfinite(tol) and tol > 0):
        raise ValueError(f"tol must be a positive number, got {tol!r}")
    if callable(forces) or callable(torques):
        raise ValueError("forces and torques must be constant for solve_static, got a callable")
    loading = Loading(model, gravity, forces, torques, distributed)
    q = model.q0.copy() if q_start is None else _start(model, q_start)
    ext = model.reduce(loading.gravity_force + loading.applied(q, loading.forces, loading.torques))
    fscale = max(np.max(np.abs(ext)), model.EI / model.length**2)
    lam, dlam, total, cuts, accepted = 0.0, 1.0 / n_increments, 0, 0, 0
    message = "converged"
    while lam < 1.0:
        trial = min(1.0, lam + dlam)
        ok, q_new, it, res, message = _newton(model, loading, q, trial, max_iter, tol, fscale)
        total += it
        if ok:
            q, lam, accepted = q_new, trial, accepted + 1
            if it <= 6:
                dlam *= 2.0
            continue
        cuts += 1
        dlam *= 0.5
        if cuts > max_cuts:
            message = (f"load factor {lam:.6g} reached; increment cut {max_cuts} times, "
                       f"last failure: {message}")
            break
    res = float(np.max(np.abs(_residual(model, loading, q, lam))))
    pos, slo = model.nodal(q)
    return StaticResult(lam >= 1.0, message, q, pos.copy(), slo.copy(), pos[-1].copy(),
                        total, res, lam, accepted)


def _start(model, q_start):
    q = np.asarray(q_start, dtype=float)
    if q.shape != (model.n_dof,) or not np.all(np.isfinite(q)):
        raise ValueError(f"q_start must be a finite array of shape ({model.n_dof},), "
                         f"got shape {q.shape}")
    return model.expand(model.reduce(q - model.q_fixed))
