"""Linearised eigen-analysis: ``(K(q) - omega^2 M) phi = 0`` on the free DOFs.

About an unstable state (a column beyond its buckling load) the lowest
eigenvalues ``omega^2`` are negative: there is no real frequency.  Such
modes are reported as ``omega = nan`` with their ``omega_squared``, and the
result's ``stable`` flag is False.  Eigenvalues within the round-off
threshold ``tau`` of :mod:`ancf_model.solvers.stability` of zero are
rigid-body (neutral) modes, ``omega = 0``.  Cost: a dense generalized
symmetric eigen-solve, ``O(n^3)`` for n free coordinates.
"""
import numpy as np
import scipy.linalg as sla

from .. import assembly
from ..validation import count
from . import stability


class EigenModes(tuple):
    """``(omega, shapes)`` (unpacks like a pair) with the signed eigenvalues.

    Attributes
    ----------
    omega : ndarray, shape (n_modes,)
        Circular frequencies [rad/s]; 0 for neutral modes, nan for unstable
        ones.
    shapes : ndarray, shape (n_modes, n_nodes, dim)
        Nodal position amplitudes, each scaled to a largest entry of 1.
    omega_squared : ndarray, shape (n_modes,)
        Eigenvalues ``omega^2`` [1/s^2], ascending, negative for unstable
        modes.
    stable : bool
        No eigenvalue below ``-tau``: the state is not unstable (the lowest
        mode is always among those computed).
    """

    def __new__(cls, omega, shapes, omega_squared, stable):
        self = super().__new__(cls, (omega, shapes))
        self.omega_squared, self.stable = omega_squared, stable
        return self

    omega = property(lambda self: self[0])
    shapes = property(lambda self: self[1])


def _check(model, n_modes, q):
    n_modes = count("n_modes", n_modes, 1, model.n_red)
    q = model.q0 if q is None else np.asarray(getattr(q, "q", q), dtype=float)
    if q.shape != (model.n_dof,) or not np.all(np.isfinite(q)):
        raise ValueError(f"about must be a StaticResult or ({model.n_dof},) coordinates")
    return n_modes, q


def eigen_modes(model, n_modes: int = 4, about=None):
    """Lowest natural frequencies and mode shapes.

    Parameters
    ----------
    model : Model
    n_modes : int
        Number of modes, in [1, n_free_dofs].
    about : StaticResult or ndarray, optional
        Configuration to linearise about (default: the reference).  About
        a loaded static state the tangent includes the geometric stiffness
        (follower-free loads only: nodal forces and gravity).

    Returns
    -------
    EigenModes
        ``omega, shapes = eigen_modes(...)`` as before: circular frequencies
        [rad/s], ascending (rigid-body modes give 0, unstable modes nan),
        and mode shapes (n_modes, n_nodes, dim); plus ``omega_squared``
        [1/s^2] (negative for unstable modes) and ``stable``.
    """
    n_modes, q = _check(model, n_modes, about)
    k = assembly.reduced_csr(model, assembly.element_kernels(model, q, 2)[2])
    m = assembly.reduced_csr(model, model.mass_elements)
    tau = stability.shift(stability.band(k, model.pattern.u),
                          assembly.banded(model, model.mass_elements))
    lam, phi = sla.eigh(k.toarray(), m.toarray(), subset_by_index=(0, n_modes - 1))
    full = (model.T @ phi).T.reshape(n_modes, model.n_nodes, 2, model.dim)[:, :, 0]
    scale = np.max(np.abs(full.reshape(n_modes, -1)), axis=1)
    full = full / np.where(scale > 0, scale, 1.0)[:, None, None]
    omega = np.where(lam < -tau, np.nan, np.sqrt(np.maximum(lam, 0.0)))
    return EigenModes(omega, full, lam, bool(lam[0] >= -tau))


def natural_frequencies(model, n_modes: int = 4, about=None) -> np.ndarray:
    """Lowest ``n_modes`` circular frequencies [rad/s], ascending.

    Rigid-body modes give 0 and unstable modes (``omega^2 < 0``) nan; see
    :func:`eigen_modes` for the signed ``omega_squared``.
    """
    return eigen_modes(model, n_modes, about)[0]
