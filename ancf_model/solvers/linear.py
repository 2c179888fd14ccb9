"""Factorizations of reduced symmetric matrices, chosen by their structure.

The iteration matrix of the implicit integrator and the mass matrix are
symmetric and, for the step sizes used in practice, positive definite.
Two storages and factorizations serve them (see
:attr:`ancf_model.model.Model.linear_solver`, :func:`choose`):

* ``"banded"``: LAPACK upper band storage, factored by the banded
  Cholesky (``dpbtrf``), ``O(n u^2)`` for ``n`` unknowns and ``u``
  super-diagonals; if the matrix is not positive definite (strong
  compression at a large step) a dense LU factorization is used instead.
  Every beam has a narrow band: the free coordinates are numbered in a
  fill-reducing node order (:func:`ancf_model.assembly.fill_order`).
* ``"sparse"``: the data array of a CSR matrix on the model's pattern,
  factored by SuperLU (``scipy.sparse.linalg.splu``) with the COLAMD
  fill-reducing column order, for meshes whose band would be wide.
"""
import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp
from scipy.linalg import lapack
from scipy.sparse.linalg import splu

#: widest band (super-diagonals) factored by the banded Cholesky: its cost
#: n u^2 stays below SuperLU's for a narrow band, and the band storage
#: (u + 1) n stays small; every beam numbering is far below it (u < 12)
MAX_BANDED_SUPERDIAGONALS = 100


def choose(pattern) -> str:
    """``"banded"`` or ``"sparse"`` for a reduced assembly pattern."""
    return "banded" if pattern.u <= MAX_BANDED_SUPERDIAGONALS else "sparse"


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


class SparseFactor:
    """SuperLU factorization (COLAMD order) of a sparse matrix; ``solve(b)``.

    Raises
    ------
    numpy.linalg.LinAlgError
        If the matrix is singular or not finite.
    """

    cholesky = False

    def __init__(self, a: sp.spmatrix):
        a = sp.csc_matrix(a)
        if not np.all(np.isfinite(a.data)):
            raise np.linalg.LinAlgError("matrix has non-finite entries")
        try:
            self._lu = splu(a, permc_spec="COLAMD")
        except RuntimeError as err:  # SuperLU: "Factor is exactly singular"
            raise np.linalg.LinAlgError(f"matrix is singular ({err})") from None

    def solve(self, b: np.ndarray) -> np.ndarray:
        """Solution of ``A x = b`` for b of shape (n,)."""
        return self._lu.solve(b)


def factorize(model, values: np.ndarray):
    """Factor a reduced symmetric matrix given in the model's storage.

    ``values`` from :func:`ancf_model.assembly.reduced` (or a linear
    combination of such arrays of one model).  The CSR data of a symmetric
    matrix is also its CSC data, which SuperLU takes without a copy.
    """
    if model.linear_solver == "banded":
        return BandedFactor(values)
    p = model.pattern
    return SparseFactor(sp.csc_matrix((values, p.indices, p.indptr), shape=(p.n_red, p.n_red)))
