"""Planar ANCF cable/beam element ``beam2d``: 2 nodes x (r, r'), 8 DOF.

Bending measure: the signed curvature ``k = (r' x r'') . e_z / |r'|**p``
with ``p = 2`` (elastic line, Gerstmayr & Irschik 2008) or ``p = 3``
(Green/Frenet, Berzeri & Shabana 2000); see :mod:`ancf_model.elements.base`.
Energy density (per unit EI) ``w = (k - k0)**2 / 2``.
"""
import numpy as np

from .base import curvature_exponent


def _rot(v: np.ndarray) -> np.ndarray:
    """Rotate planar vectors by +90 degrees: ``J v = (-v_y, v_x)``."""
    return np.stack((-v[..., 1], v[..., 0]), axis=-1)


def curvature(a: np.ndarray, b: np.ndarray, strain: str, order: int = 1):
    """Signed curvature and its derivatives with respect to ``(r', r'')``.

    Parameters
    ----------
    a, b : ndarray, shape (..., 2)
        ``r'`` and ``r''`` at quadrature points.
    strain : str
        Strain model, selects the exponent ``p``.
    order : int
        0, 1 or 2: value, + gradient (..., 4), + Hessian (..., 4, 4).
    """
    p = curvature_exponent(strain)
    g = np.sum(a * a, axis=-1)
    c = a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]
    h = g ** (-0.5 * p)
    k = c * h
    if order == 0:
        return (k,)
    h1 = -0.5 * p * h / g
    dc_da = -_rot(b)
    dc_db = _rot(a)
    grad = np.concatenate((h[..., None] * dc_da + (2.0 * c * h1)[..., None] * a,
                           h[..., None] * dc_db), axis=-1)
    if order == 1:
        return k, grad
    h2 = 0.5 * p * (0.5 * p + 1.0) * h / (g * g)
    outer = np.einsum
    haa = (2.0 * h1[..., None, None] * (outer("...i,...j->...ij", a, dc_da)
                                        + outer("...i,...j->...ij", dc_da, a))
           + (2.0 * c * h1)[..., None, None] * np.eye(2)
           + (4.0 * c * h2)[..., None, None] * outer("...i,...j->...ij", a, a))
    minus_j = np.array([[0.0, 1.0], [-1.0, 0.0]])
    hab = h[..., None, None] * minus_j + 2.0 * h1[..., None, None] * outer(
        "...i,...j->...ij", a, dc_db)
    hess = np.zeros(a.shape[:-1] + (4, 4), dtype=np.result_type(a, b))
    hess[..., :2, :2] = haa
    hess[..., :2, 2:] = hab
    hess[..., 2:, :2] = np.swapaxes(hab, -1, -2)
    return k, grad, hess


def bending_energy(a, b, k0, strain: str, order: int = 1):
    """Bending energy density per unit EI, ``w = (k - k0)**2 / 2``.

    Returns ``w`` and, for ``order >= 1``, its gradient (..., 4) and, for
    ``order >= 2``, its Hessian (..., 4, 4) with respect to ``(r', r'')``.
    ``k0`` (...) is the reference curvature [1/m].
    """
    out = curvature(a, b, strain, order)
    dk = out[0] - k0
    w = 0.5 * dk * dk
    if order == 0:
        return (w,)
    grad = dk[..., None] * out[1]
    if order == 1:
        return w, grad
    hess = (out[1][..., :, None] * out[1][..., None, :]
            + dk[..., None, None] * out[2])
    return w, grad, hess


def reference_curvature(a, b, strain: str) -> np.ndarray:
    """Reference value ``k0`` stored by the model (signed curvature)."""
    return curvature(a, b, strain, 0)[0]


def curvature_gradient(a, b, strain: str) -> np.ndarray:
    """Gradient of the curvature component(s), shape (..., 1, 4), for damping."""
    return curvature(a, b, strain, 1)[1][..., None, :]


def hot_stack(model, x: np.ndarray) -> np.ndarray:
    """Quadrature-point forces for ``M acc + dU/dq`` in 2D (time-loop hot path).

    ``x`` (ne, 3 n, 4) holds ``G_dyn @ [q | acc]``: rows ``r'``, ``r''`` and
    ``r`` at the ``n`` shared Gauss points (see
    :func:`ancf_model.assembly.inertia_and_internal_force`).  Planar vectors
    are complex numbers ``a = a_x + i a_y`` (``a x b = Im(conj(a) b)``,
    ``J a = i a``), which halves the number of array operations; the result
    equals the generic kernels to round-off (tested).  Returns the stack
    (ne, 3 n, 2) to be multiplied by ``G_dyn^T``.
    """
    hot, n = model.constants, model.element.n_gauss
    z = x.view(np.complex128)
    a, b = z[:, :n, 0], z[:, n:2 * n, 0]
    out = np.empty(z.shape[:2], dtype=np.complex128)
    norm = np.abs(a)
    g = norm * norm
    c = (a.conjugate() * b).imag                          # r' x r''
    if model.strain == "elastic-line":
        axial = hot["ea_w"] - hot["ea_w_one_eps0"] / norm  # EA w (|r'| - 1 - eps0) / |r'|
        k = c / g                                         # curvature
        s2 = (hot["ei_w2"] * (k - model.k0) if hot["curved"] else hot["ei_w2"] * k) / g
        axial -= s2 * k                                   # ... - 2 EI w (k - k0) k / |r'|^2
    else:
        axial = hot["ea_w"] * (0.5 * g - 0.5 - model.eps0)
        gn = g * norm
        k = c / gn
        s2 = (hot["ei_w2"] * (k - model.k0) if hot["curved"] else hot["ei_w2"] * k) / gn
        axial -= 1.5 * s2 * c / g
    np.subtract(axial * a, 0.5j * (s2 * b), out=out[:, :n])
    np.multiply(0.5j * s2, a, out=out[:, n:2 * n])
    np.multiply(hot["rho_a_w"], z[:, 2 * n:, 1], out=out[:, 2 * n:])
    return out.view(np.float64).reshape(z.shape[0], z.shape[1], 2)
