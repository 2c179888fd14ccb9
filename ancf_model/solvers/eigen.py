"""Linearised eigen-analysis: ``(K(q) - omega^2 M) phi = 0`` on the free DOFs."""
import numpy as np
import scipy.linalg as sla

from .. import assembly


def _check(model, n_modes, q):
    if isinstance(n_modes, bool) or not isinstance(n_modes, (int, np.integer)) \
            or not 1 <= n_modes <= model.n_red:
        raise ValueError(f"n_modes must be an integer in [1, {model.n_red}], got {n_modes!r}")
    q = model.q0 if q is None else np.asarray(getattr(q, "q", q), dtype=float)
    if q.shape != (model.n_dof,) or not np.all(np.isfinite(q)):
        raise ValueError(f"about must be a StaticResult or ({model.n_dof},) coordinates")
    return int(n_modes), q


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
    omega : ndarray, shape (n_modes,)
        Circular frequencies [rad/s], ascending (rigid-body modes give 0).
    shapes : ndarray, shape (n_modes, n_nodes, dim)
        Nodal position amplitudes, each scaled to a largest entry of 1.
    """
    n_modes, q = _check(model, n_modes, about)
    k = assembly.reduced_csr(model, assembly.element_kernels(model, q, 2)[2]).toarray()
    m = assembly.reduced_csr(model, model.mass_elements).toarray()
    lam, phi = sla.eigh(k, m, subset_by_index=(0, n_modes - 1))
    full = (model.T @ phi).T.reshape(n_modes, model.n_nodes, 2, model.dim)[:, :, 0]
    scale = np.max(np.abs(full.reshape(n_modes, -1)), axis=1)
    full = full / np.where(scale > 0, scale, 1.0)[:, None, None]
    return np.sqrt(np.maximum(lam, 0.0)), full


def natural_frequencies(model, n_modes: int = 4, about=None) -> np.ndarray:
    """Lowest ``n_modes`` circular frequencies [rad/s], ascending."""
    return eigen_modes(model, n_modes, about)[0]
