"""Definiteness of a reduced tangent: singular starts and stability of equilibria.

The sign of the lowest eigenvalue ``omega_1^2`` of the pencil
``(K, M)`` (reduced tangent, reduced mass) decides both questions the static
solver asks:

* a start is *singular* (a free rigid rotation about a pin, a cable with
  no stiffness out of its plane) when ``omega_1^2 <= tau``;
* an equilibrium is *unstable* when ``omega_1^2 < -tau``.

Neither needs the eigenvalue itself: by Sylvester's law of inertia,
``omega_1^2 > s`` exactly when ``K - s M`` is positive definite, which one
banded Cholesky factorization (LAPACK ``dpbtrf``) decides in
``O(n u^2)`` operations (n free coordinates, u super-diagonals: about
the cost of one Newton step).  For a wide band (plates,
:func:`definite`) the same question is put to a sparse ``L D L^T``
factorization with diagonal pivots (SuperLU, symmetric order): positive
definite exactly when every pivot of ``D`` is positive.  The threshold ``tau = RELATIVE_SHIFT *
max_i K_ii / M_ii`` lies far above the round-off of a zero eigenvalue
(``~ 1e-16 omega_max^2``) and far below the physical ``omega_1^2`` of
any beam the solvers can integrate.
"""
import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp
from scipy.linalg import lapack

from .linear import MAX_BANDED_SUPERDIAGONALS, band, diagonal_pivots

#: zero-eigenvalue threshold relative to the largest diagonal ratio K_ii / M_ii
RELATIVE_SHIFT = 1e-12
#: largest model for which a failure message counts the zero modes (dense, O(n^3))
MAX_DENSE = 2000


def shift(k_band: np.ndarray, m_band: np.ndarray) -> float:
    """The threshold ``tau`` [1/s^2] of a tangent and mass in band storage."""
    return RELATIVE_SHIFT * float(np.max(np.abs(k_band[-1]) / m_band[-1]))


def exceeds(k_band: np.ndarray, m_band: np.ndarray, s: float) -> bool:
    """Whether every eigenvalue of ``(K, M)`` exceeds ``s`` [1/s^2]."""
    ab = k_band - s * m_band
    if not np.all(np.isfinite(ab)):
        return False
    return lapack.dpbtrf(ab, lower=0)[1] == 0


def threshold(k: sp.spmatrix, m_diagonal: np.ndarray) -> float:
    """:func:`shift` from the diagonals: ``RELATIVE_SHIFT max |K_ii| / M_ii``."""
    return RELATIVE_SHIFT * float(np.max(np.abs(k.diagonal()) / m_diagonal))


def definite(k: sp.spmatrix, mass, s: float, u: int) -> bool:
    """Whether every eigenvalue of ``(K, M)`` exceeds ``s`` [1/s^2].

    ``mass`` holds the reduced mass as ``csr`` and, for a narrow band, ``band``
    (LAPACK upper band storage); ``u`` is the pattern's number of super-diagonals.  Up to
    :data:`~ancf_model.solvers.linear.MAX_BANDED_SUPERDIAGONALS` one banded
    Cholesky (:func:`exceeds`), above it the pivots of a sparse ``L D L^T``.
    """
    if u <= MAX_BANDED_SUPERDIAGONALS:
        return exceeds(band(k, u), mass.band, s)
    a = sp.csc_matrix(0.5 * (k + k.T) - s * mass.csr)
    if not np.all(np.isfinite(a.data)):
        return False
    lu = diagonal_pivots(a)
    return lu is not None and bool(np.all(lu.U.diagonal() > 0.0))


def zero_modes(k: sp.spmatrix, m: sp.spmatrix, tau: float):
    """Number of eigenvalues of ``(K, M)`` in ``[-tau, tau]``; None for large models."""
    if k.shape[0] > MAX_DENSE:
        return None
    kd = k.toarray()
    lam = sla.eigh(0.5 * (kd + kd.T), m.toarray(), eigvals_only=True)
    return int(np.sum(np.abs(lam) <= tau))
