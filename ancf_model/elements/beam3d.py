"""Spatial ANCF cable element ``beam3d``: 2 nodes x (r, r'), 12 DOF, no torsion.

Curvature vector ``k = (r' x r'') / |r'|**p`` (``p`` as in ``beam2d``).  Its
square is written through the invariants ``g = a.a``, ``beta = b.b``,
``d = a.b`` (``a = r'``, ``b = r''``; Lagrange's identity):
``K2 = |k|**2 = (g beta - d**2) / g**p``.  The energy density per unit EI is
``w = (|k| - |k0|)**2 / 2 = (K2 - 2 |k0| sqrt(K2) + |k0|**2) / 2``, which is
objective (frame indifferent) and, for a straight reference (``k0 = 0``),
the smooth ``K2 / 2``.
"""
import numpy as np

from .base import axial_strain, curvature_exponent


def _outer(u, v):
    return u[..., :, None] * v[..., None, :]


def _curvature_squared(a, b, strain: str, order: int):
    """``K2`` and its gradient (..., 6) / Hessian (..., 6, 6)."""
    p = curvature_exponent(strain)
    g = np.sum(a * a, axis=-1)
    beta = np.sum(b * b, axis=-1)
    d = np.sum(a * b, axis=-1)
    gp = g ** (-p)
    k2 = beta * g * gp - d * d * gp
    if order == 0:
        return (k2,)
    zero = np.zeros_like(a)
    dg = np.concatenate((2.0 * a, zero), axis=-1)
    dbeta = np.concatenate((zero, 2.0 * b), axis=-1)
    dd = np.concatenate((b, a), axis=-1)
    f_g = (1 - p) * beta * gp + p * d * d * gp / g
    f_b = g * gp
    f_d = -2.0 * d * gp
    grad = f_g[..., None] * dg + f_b[..., None] * dbeta + f_d[..., None] * dd
    if order == 1:
        return k2, grad
    f_gg = -p * (1 - p) * beta * gp / g - p * (p + 1) * d * d * gp / (g * g)
    f_gb = (1 - p) * gp
    f_gd = 2.0 * p * d * gp / g
    f_dd = -2.0 * gp
    eye = np.eye(3)
    hess = np.zeros(a.shape[:-1] + (6, 6), dtype=grad.dtype)
    hess[..., :3, :3] += 2.0 * f_g[..., None, None] * eye
    hess[..., 3:, 3:] += 2.0 * f_b[..., None, None] * eye
    hess[..., :3, 3:] += f_d[..., None, None] * eye
    hess[..., 3:, :3] += f_d[..., None, None] * eye
    hess += (f_gg[..., None, None] * _outer(dg, dg)
             + f_gb[..., None, None] * (_outer(dg, dbeta) + _outer(dbeta, dg))
             + f_gd[..., None, None] * (_outer(dg, dd) + _outer(dd, dg))
             + f_dd[..., None, None] * _outer(dd, dd))
    return k2, grad, hess


def bending_energy(a, b, k0, strain: str, order: int = 1):
    """Bending energy density per unit EI, ``w = (|k| - k0)**2 / 2``.

    ``k0`` (...) is the magnitude of the reference curvature [1/m].  Returns
    ``w`` and, for ``order >= 1``, the gradient (..., 6), for ``order >= 2``
    the Hessian (..., 6, 6) with respect to ``(r', r'')``.
    """
    out = _curvature_squared(a, b, strain, order)
    k2 = out[0]
    curved = k0 != 0
    root = np.sqrt(np.where(curved, k2, 1.0))
    w = 0.5 * (k2 - 2.0 * k0 * root * curved + k0 * k0)
    if order == 0:
        return (w,)
    psi1 = np.where(curved, 1.0 - k0 / root, 1.0)
    grad = 0.5 * psi1[..., None] * out[1]
    if order == 1:
        return w, grad
    psi2 = np.where(curved, 0.5 * k0 / (root * root * root), 0.0)
    hess = 0.5 * (psi2[..., None, None] * _outer(out[1], out[1])
                  + psi1[..., None, None] * out[2])
    return w, grad, hess


def reference_curvature(a, b, strain: str) -> np.ndarray:
    """Reference value stored by the model: curvature magnitude ``|k0|``.

    ``K2`` suffers cancellation for a straight reference and may come out
    slightly negative; it is clipped at zero (the model then zeroes
    round-off curvatures, see :func:`ancf_model.model.build_model`).
    """
    return np.sqrt(np.maximum(_curvature_squared(a, b, strain, 0)[0], 0.0))


def _cross_matrix(v):
    z = np.zeros(v.shape[:-1])
    return np.stack((np.stack((z, -v[..., 2], v[..., 1]), -1),
                     np.stack((v[..., 2], z, -v[..., 0]), -1),
                     np.stack((-v[..., 1], v[..., 0], z), -1)), -2)


def curvature_gradient(a, b, strain: str) -> np.ndarray:
    """Jacobian of the curvature vector, shape (..., 3, 6), for damping."""
    p = curvature_exponent(strain)
    g = np.sum(a * a, axis=-1)
    h = g ** (-0.5 * p)
    h1 = -0.5 * p * h / g
    c = np.cross(a, b)
    da = -h[..., None, None] * _cross_matrix(b) + 2.0 * h1[..., None, None] * _outer(c, a)
    db = h[..., None, None] * _cross_matrix(a)
    return np.concatenate((da, db), axis=-1)


def hot_stack(model, x: np.ndarray) -> np.ndarray:
    """Quadrature-point forces for ``M acc + dU/dq`` in 3D (see beam2d.hot_stack)."""
    hot, n = model.constants, model.element.n_gauss
    a, b, acc = x[:, :n, :3], x[:, n:2 * n, :3], x[:, 2 * n:, 3:]
    eps, grad = axial_strain(a, model.strain, 1)
    gb = 0.5 * hot["ei_w2"][..., None] * bending_energy(a, b, model.k0, model.strain, 1)[1]
    return np.concatenate(((hot["ea_w"] * (eps - model.eps0))[..., None] * grad + gb[..., :3],
                           gb[..., 3:], hot["rho_a_w"][..., None] * acc), axis=1)
