"""Factorizations of reduced symmetric banded matrices.

The iteration matrix of the implicit integrator is symmetric and, for the
step sizes used in practice, positive definite: it is factored by LAPACK's
banded Cholesky (``dpbtrf``), ``O(n u^2)`` for ``n`` unknowns and ``u``
super-diagonals.  If it is not positive definite (strong compression at a
large step) a dense LU factorization is used instead.
"""
import numpy as np
import scipy.linalg as sla
from scipy.linalg import lapack


def band_to_dense(ab: np.ndarray) -> np.ndarray:
    """Symmetric dense matrix from LAPACK upper band storage (u + 1, n)."""
    u, n = ab.shape[0] - 1, ab.shape[1]
    out = np.zeros((n, n))
    for k in range(u + 1):
        diag = ab[u - k, k:]
        out[np.arange(n - k), np.arange(k, n)] = diag
        out[np.arange(k, n), np.arange(n - k)] = diag
    return out


class BandedFactor:
    """Factorization of a symmetric banded matrix; ``solve(b)`` solves ``A x = b``.

    Raises
    ------
    numpy.linalg.LinAlgError
        If the matrix is singular or not finite.
    """

    def __init__(self, ab: np.ndarray):
        if not np.all(np.isfinite(ab)):
            raise np.linalg.LinAlgError("matrix has non-finite entries")
        c, info = lapack.dpbtrf(ab, lower=0)
        self.cholesky = info == 0
        if self.cholesky:
            self._c = c
        else:
            self._lu = sla.lu_factor(band_to_dense(ab), check_finite=False)
            if np.any(np.diag(self._lu[0]) == 0.0):
                raise np.linalg.LinAlgError("matrix is singular")

    def solve(self, b: np.ndarray) -> np.ndarray:
        """Solution of ``A x = b`` for b of shape (n,)."""
        if self.cholesky:
            x, _ = lapack.dpbtrs(self._c, b, lower=0)
            return x
        return sla.lu_solve(self._lu, b, check_finite=False)
