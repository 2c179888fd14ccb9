"""Linearised eigen-analysis: ``(K(q) - omega^2 M) phi = 0`` on the free DOFs.

About an unstable state (a column beyond its buckling load) the lowest
eigenvalues ``omega^2`` are negative: there is no real frequency.  Such
modes are reported as ``omega = nan`` with their ``omega_squared``, and the
result's ``stable`` flag is False (below ``-tau``, the threshold of
:mod:`ancf_model.solvers.stability`).  Eigenvalues within ``NEUTRAL * tau``
of zero (about the round-off of the eigen-solve) are rigid-body (neutral)
modes, ``omega = 0``; between that and ``-tau`` a mode is neutral within
round-off and reported with the root of ``|omega^2|``.

Cost: up to ``MAX_DENSE`` free coordinates a dense symmetric eigen-solve of
the shift-inverted pencil (below), ``O(n^3)``.  Larger models use sparse Lanczos (``eigsh``) in
shift-invert mode about a shift ``sigma`` below the lowest eigenvalue, so
that the eigenvalues nearest ``sigma`` are the lowest ones: ``sigma``
starts at ``-SHIFT_TAUS * tau`` and is pushed down by factors of
``SHIFT_GROWTH`` until ``K - sigma M`` is positive definite (one banded
Cholesky each, see :func:`ancf_model.solvers.stability.exceeds`); the
shift-inverted operator is solved with the model's own factorization
(:func:`ancf_model.solvers.linear.factorize`).
"""
import numpy as np
import scipy.linalg as sla
from scipy.sparse.linalg import LinearOperator, eigsh

from .. import assembly, system
from ..validation import count
from . import linear, stability

#: |omega^2| below NEUTRAL * tau is a neutral (rigid-body) mode, omega = 0: tau is
#: 1e-12 of the largest K_ii / M_ii, so this is 1e-14 of it, ~45 times the round-off
#: (eps * largest eigenvalue) of the eigen-solve
NEUTRAL = 1e-2
#: most free coordinates solved by the dense eigen-solver (about 0.3 s at 1000)
MAX_DENSE = 1000
#: first shift of the sparse path, in units of -tau: just below the rigid-body zeros
SHIFT_TAUS = 10.0
#: factor by which the shift is pushed down while K - sigma M is not definite
SHIFT_GROWTH = 10.0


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
        Number of modes, in [1, n_free_dofs] (default 4).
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
    ke = system.stiffness_blocks(model, q)
    k = assembly.reduced_csr(model, ke)
    m = assembly.reduced_csr(model, system.mass_blocks(model))
    kb, mb = stability.band(k, model.pattern.u), assembly.banded(model, system.mass_blocks(model))
    tau = stability.shift(kb, mb)
    if model.n_red <= MAX_DENSE or n_modes >= model.n_red - 1:
        lam, phi = _lowest_dense((k.toarray(), m.toarray()), (kb, mb), n_modes, tau)
    else:
        lam, phi = _lowest_sparse(model, ke, (k, m), (kb, mb), n_modes, tau)
    full = np.stack([model.nodal(column)[0] for column in (model.T @ phi).T])
    scale = np.max(np.abs(full.reshape(n_modes, -1)), axis=1)
    full = full / np.where(scale > 0, scale, 1.0)[:, None, None]
    neutral = np.abs(lam) <= NEUTRAL * tau  # rigid-body modes: round-off of a zero
    omega = np.where(lam < -tau, np.nan, np.sqrt(np.where(neutral, 0.0, np.abs(lam))))
    return EigenModes(omega, full, lam, bool(lam[0] >= -tau))


def _shift_below(bands, tau) -> float:
    """A shift ``sigma`` [1/s^2] below every eigenvalue: ``K - sigma M`` definite."""
    sigma = -SHIFT_TAUS * tau
    while not stability.exceeds(*bands, sigma):
        sigma *= SHIFT_GROWTH
    return sigma


def _lowest_dense(matrices, bands, n_modes, tau):
    """The ``n_modes`` lowest eigenpairs of dense ``(K, M)``, shift-inverted.

    With ``K - sigma M = L L^T`` (``sigma`` below every eigenvalue) the
    lowest ``lambda`` are ``sigma + 1 / mu`` for the largest eigenvalues
    ``mu`` of ``L^-1 M L^-T``: computed to round-off relative to the largest
    ``mu``, i.e. accurate for the lowest modes even when ``M`` is badly
    conditioned (a heavy point mass on a light beam), where the generalized
    solver (Cholesky of ``M``) loses the lowest ones.
    """
    k, m = matrices
    sigma = _shift_below(bands, tau)
    low = sla.cholesky(k - sigma * m, lower=True)
    c = sla.solve_triangular(low, sla.solve_triangular(low, m, lower=True).T, lower=True)
    n = c.shape[0]
    mu, y = sla.eigh(0.5 * (c + c.T), subset_by_index=(n - n_modes, n - 1))
    phi = sla.solve_triangular(low.T, y, lower=False)
    lam = sigma + 1.0 / mu
    order = np.argsort(lam)
    return lam[order], phi[:, order]


def _lowest_sparse(model, ke, matrices, bands, n_modes, tau):
    """The ``n_modes`` lowest eigenpairs of ``(K, M)`` by shift-invert Lanczos.

    ``ke`` are the element tangents, ``matrices`` the reduced ``(K, M)``
    (CSR), ``bands`` the same in band storage.  The shift ``sigma`` lies
    below every eigenvalue (``K - sigma M`` positive definite), so the
    eigenvalues nearest it are the lowest.
    """
    sigma = _shift_below(bands, tau)
    shifted = assembly.reduced(model, ke - sigma * system.mass_blocks(model))
    op = LinearOperator(matrices[0].shape, matvec=linear.factorize(model, shifted).solve,
                        dtype=float)
    lam, phi = eigsh(matrices[0], n_modes, M=matrices[1], sigma=sigma, which="LM", OPinv=op)
    order = np.argsort(lam)
    return lam[order], phi[:, order]


def natural_frequencies(model, n_modes: int = 4, about=None) -> np.ndarray:
    """Lowest ``n_modes`` circular frequencies [rad/s], ascending.

    The generalized eigenproblem ``K(q) phi = omega^2 M phi`` on the free
    coordinates (supports and joints removed by the constraint map), with the
    tangent stiffness ``K`` at the reference or at ``about`` and the constant
    mass matrix ``M`` (point masses included).  Solved shift-inverted about a
    shift below the lowest eigenvalue: dense (``eigh``) up to 1000 free
    coordinates, sparse Lanczos (``eigsh``) above; see :func:`eigen_modes`.

    Parameters
    ----------
    model : Model
        A beam, plate or joined model.
    n_modes : int
        Number of frequencies, 1 <= ``n_modes`` <= the number of free
        coordinates (default 4).
    about : StaticResult or ndarray of shape (n_dof,), optional
        Configuration to linearise about (default: the stress-free reference).
        About a loaded static state the tangent includes the geometric
        stiffness of nodal forces and gravity (follower-free loads).

    Returns
    -------
    ndarray, shape (n_modes,)
        Circular frequencies omega [rad/s] (divide by 2 pi for Hz), ascending.
        Rigid-body (neutral) modes give 0; unstable ones (omega^2 < 0, e.g. a
        buckled state) give nan -- :func:`eigen_modes` has the signed
        ``omega_squared`` [1/s^2], the mode shapes and ``stable``.

    Raises
    ------
    ValueError
        ``n_modes`` out of range, or ``about`` of the wrong size or not finite.

    Examples
    --------
    >>> import ancf_model as am
    >>> beam = am.straight_beam("beam2d", length=1.0, n_elements=16,
    ...                         youngs_modulus=2.1e11, density=7800.0, area=1e-4,
    ...                         second_moment=1e-10, root="clamped")
    >>> omega = am.natural_frequencies(beam, n_modes=2)   # [rad/s]
    >>> round(float(omega[0] / (1.87510407**2 * (2.1e11 * 1e-10 / (7800.0 * 1e-4))**0.5)), 6)
    1.0
    """
    return eigen_modes(model, n_modes, about)[0]
