"""Conventions shared by every beam element, Hermite shape functions, axial kernel.

Conventions (written down once for the whole package)
-----------------------------------------------------
* Parametrisation: an element of reference length ``l`` is parametrised by
  ``xi = x / l`` in [0, 1]; ``x`` is the arc length of the reference
  configuration, so strains are measured per unit reference length.
* DOF order is node-major: node ``k`` carries ``[r (dim), r' (dim)]`` where
  ``r' = dr/dx`` is the (finite, unnormalised) slope vector.  An element's
  12 (3D) or 8 (2D) DOFs are its two nodes' DOFs (``Model.dof_index``).
* Nodal-vector index: the global coordinate vector viewed as
  ``q.reshape(2 * n_nodes, dim)``; element ``e`` from node ``a`` to node
  ``b`` (``mesh.connectivity[e]``) uses rows ``2a, 2a+1, 2b, 2b+1``
  (r_a, r'_a, r_b, r'_b; ``Model.element_index``), the order of the
  Hermite functions.  For the chain ``0-1-2-...`` these are ``2e .. 2e+3``.
* Residual sign: ``r(q, v, a) = M a + Q_int(q, v) - Q_ext(t, q)``.
  ``Q_int = dU/dq`` (+ damping) is the *internal* force; the tangent
  stiffness is ``K = dQ_int/dq``.
* Gradients of strain measures are taken with respect to ``a = r'`` and
  ``b = r''`` at a quadrature point; element kernels return them stacked
  over (elements, quadrature points) and are written with ``sqrt(sum(..))``
  instead of ``norm`` so that they accept complex input (complex-step tests).

Strain models (``strain=``)
---------------------------
``"elastic-line"`` (default; Gerstmayr & Irschik, J. Sound Vib. 318 (2008)
461-487, doi:10.1016/j.jsv.2008.04.019): ``eps = |r'| - 1``,
curvature ``k = (r' x r'') / |r'|**2``.  Converges to the extensible
elastica with normal force ``N = EA eps``.

``"green"`` (Berzeri & Shabana, J. Sound Vib. 235 (2000) 539-565,
doi:10.1006/jsvi.1999.2935): ``eps = (r'.r' - 1) / 2``,
curvature ``k = (r' x r'') / |r'|**3`` (Frenet curvature).

Strain energy ``U = 1/2 int (EA (eps - eps0)**2 + EI (k - k0)**2) dx`` with
``eps0``, ``k0`` the values in the reference configuration, so a curved
reference is stress free.  Full Gauss integration: 5 points per element for
the axial term (integrand of high degree; 3 would under-integrate it) and
the same 5 points for the bending term (3 would suffice; sharing the points
lets the time-loop kernel evaluate ``r'`` and ``|r'|`` once for both).
"""
import numpy as np

STRAIN_MODELS = ("elastic-line", "green")
#: Gauss points per element for the axial and the bending term.
N_GAUSS_AXIAL = 5
N_GAUSS_BENDING = N_GAUSS_AXIAL  # shared points (the kernels rely on it)


def hermite(xi: np.ndarray, lengths: np.ndarray, derivative: int) -> np.ndarray:
    """Cubic Hermite shape functions or their x-derivatives.

    Parameters
    ----------
    xi : ndarray, shape (n_points,)
        Points in [0, 1].
    lengths : ndarray, shape (n_elements,)
        Element reference lengths ``l`` [m].
    derivative : {0, 1, 2}
        Order of the derivative with respect to ``x = xi * l``.

    Returns
    -------
    ndarray, shape (n_elements, n_points, 4)
        ``s1 .. s4`` (for r_a, r'_a, r_b, r'_b) at each point.
    """
    x = np.asarray(xi, dtype=float)[None, :]
    l = np.asarray(lengths, dtype=float)[:, None]
    one = np.ones_like(x)
    if derivative == 0:
        cols = (1 - 3 * x**2 + 2 * x**3, l * (x - 2 * x**2 + x**3),
                3 * x**2 - 2 * x**3, l * (x**3 - x**2))
    elif derivative == 1:
        cols = ((-6 * x + 6 * x**2) / l, (1 - 4 * x + 3 * x**2) * one,
                (6 * x - 6 * x**2) / l, (3 * x**2 - 2 * x) * one)
    elif derivative == 2:
        cols = ((-6 + 12 * x) / l**2, (-4 + 6 * x) / l,
                (6 - 12 * x) / l**2, (6 * x - 2) / l)
    else:
        raise ValueError(f"derivative must be 0, 1 or 2, got {derivative!r}")
    return np.stack(np.broadcast_arrays(*cols), axis=-1)


def axial_strain(a: np.ndarray, strain: str, order: int = 1):
    """Axial strain and its derivatives with respect to the slope ``a = r'``.

    Parameters
    ----------
    a : ndarray, shape (..., dim)
        Slope vectors at quadrature points.
    strain : {"elastic-line", "green"}
        Strain model.
    order : int
        0: value only; 1: value and gradient; 2: also the Hessian.

    Returns
    -------
    eps : ndarray, shape (...)
    grad : ndarray, shape (..., dim), if ``order >= 1``
    hess : ndarray, shape (..., dim, dim), if ``order >= 2``
    """
    g = np.sum(a * a, axis=-1)
    if strain == "elastic-line":
        n = np.sqrt(g)
        eps = n - 1.0
        f1 = 0.5 / n                     # d eps / d g
        f2 = -0.25 / (n * g)             # d2 eps / d g2
    else:
        eps = 0.5 * (g - 1.0)
        f1 = 0.5 * np.ones_like(g)
        f2 = None
    if order == 0:
        return (eps,)
    grad = 2.0 * f1[..., None] * a
    if order == 1:
        return eps, grad
    dim = a.shape[-1]
    hess = 2.0 * f1[..., None, None] * np.eye(dim)
    if f2 is not None:
        hess = hess + 4.0 * f2[..., None, None] * a[..., :, None] * a[..., None, :]
    return eps, grad, hess


def curvature_exponent(strain: str) -> int:
    """Power ``p`` of ``|r'|`` in the curvature ``k = (r' x r'') / |r'|**p``."""
    return 2 if strain == "elastic-line" else 3
