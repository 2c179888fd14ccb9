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
  factored by SuperLU (``scipy.sparse.linalg.splu``) for meshes whose band
  would be wide (plates).  First as a Cholesky factorization would be: a
  symmetric minimum-degree order of ``A^T + A`` and diagonal pivots
  (:data:`SYMMETRIC`), which keeps the fill of a 2D mesh near ``n log n``;
  pivoting would destroy it, since a plate's bending entries are ~(L/h)^2
  smaller than its membrane entries (a 16 x 16 plate48 tangent: 0.12 s
  against 3.3 s with threshold pivoting, 0.25 s with COLAMD).  If a test
  solve shows that the diagonal pivots were not stable (backward error above
  :data:`BACKWARD_ERROR`: an indefinite or strongly unsymmetric matrix) or
  one vanishes, the matrix is factored again with partial pivoting in the
  COLAMD column order.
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
#: SuperLU options of the first attempt: symmetric order, diagonal pivots
SYMMETRIC = dict(permc_spec="MMD_AT_PLUS_A", diag_pivot_thresh=0.0,
                 options=dict(SymmetricMode=True))
#: largest backward error ``|A x - b| / (|A| |x| + |b|)`` (max norms) of the test
#: solve accepted from diagonal pivots; a stable factorization gives ~1e-16 times
#: the pivot growth
BACKWARD_ERROR = 1e-10


def choose(pattern) -> str:
    """``"banded"`` or ``"sparse"`` for a reduced assembly pattern."""
    return "banded" if pattern.u <= MAX_BANDED_SUPERDIAGONALS else "sparse"


def band(k: sp.spmatrix, u: int) -> np.ndarray:
    """Symmetric part of ``k`` (n, n) in LAPACK upper band storage (u + 1, n).

    Entries outside the band are dropped; the reduced ANCF matrices have
    none.
    """
    c = sp.coo_matrix(0.5 * (k + k.T))
    keep = (c.row <= c.col) & (c.col - c.row <= u)
    ab = np.zeros((u + 1, k.shape[0]))
    np.add.at(ab, (u + c.row[keep] - c.col[keep], c.col[keep]), c.data[keep])
    return ab


def symmetric_values(model, k: sp.spmatrix) -> np.ndarray:
    """The symmetric part of a reduced matrix ``k`` (n_red, n_red) in the storage of
    :func:`factorize` (band, or CSR data on the model's pattern).

    Entries off the model's pattern are dropped: matrices of element or nodal blocks
    (the load stiffness of :meth:`ancf_model.loads.Loading.dependent_stiffness`)
    have none.
    """
    p = model.pattern
    if model.linear_solver == "banded":
        return band(k, p.u)
    sym = sp.csr_matrix(0.5 * (k + k.T))
    rows = np.repeat(np.arange(p.n_red), np.diff(p.indptr))
    return np.asarray(sym[rows, p.indices]).ravel()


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


def diagonal_pivots(a: sp.csc_matrix):
    """SuperLU factorization of ``a`` with :data:`SYMMETRIC` options, or None when a
    pivot vanished or the row order had to change (so it is not ``L D U``)."""
    try:
        lu = splu(a, **SYMMETRIC)
    except RuntimeError:  # SuperLU: "Factor is exactly singular"
        return None
    return lu if np.array_equal(lu.perm_r, lu.perm_c) else None


def _stable(a: sp.csc_matrix, lu) -> bool:
    """Whether a test solve with ``lu`` has a backward error below :data:`BACKWARD_ERROR`."""
    x0 = 1.0 + (np.arange(a.shape[0]) % 7) / 7.0
    b = a @ x0
    x = lu.solve(b)
    if not np.all(np.isfinite(x)):
        return False
    norm_a = float(abs(a).sum(axis=1).max())
    err = np.max(np.abs(a @ x - b)) / (norm_a * np.max(np.abs(x)) + np.max(np.abs(b)))
    return bool(err <= BACKWARD_ERROR)


class SparseFactor:
    """SuperLU factorization of a sparse matrix (see the module docstring); ``solve(b)``.

    Attributes
    ----------
    pivoted : bool
        Whether the diagonal pivots were refused and partial pivoting used.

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
        lu = diagonal_pivots(a)
        self.pivoted = lu is None or not _stable(a, lu)
        if self.pivoted:
            try:
                lu = splu(a, permc_spec="COLAMD")
            except RuntimeError as err:  # SuperLU: "Factor is exactly singular"
                raise np.linalg.LinAlgError(f"matrix is singular ({err})") from None
        self._lu = lu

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
