"""Energies of a planar beam state, computed independently of ancf_model.

Written from the formulas (REFERENCE.md section 1), not from the library's
tables: the Hermite functions are differentiated here, and the integrals use
12-point Gauss-Legendre quadrature per element (the library: 5 points).

* kinetic  T = 1/2 int rho A |r_t|^2 dx   (a degree-6 polynomial: exact)
* gravity  V = -int rho A g . r dx        (degree 3: exact)
* strain   U = 1/2 int (EA (|r'| - 1)^2 + EI k^2) dx, k = (r' x r'') / |r'|^2,
  elastic-line strain, straight stress-free reference (not polynomial: the
  two quadratures differ by their quadrature errors).
"""
import numpy as np

XI, WEIGHT = np.polynomial.legendre.leggauss(12)
XI, WEIGHT = 0.5 * (XI + 1.0), 0.5 * WEIGHT


def _hermite(x, l):
    """Rows: s, s', s'' of s1..s4 (REFERENCE.md) at x in [0, 1], element length l."""
    s = np.stack((1 - 3 * x**2 + 2 * x**3, l * (x - 2 * x**2 + x**3),
                  3 * x**2 - 2 * x**3, l * (x**3 - x**2)), axis=1)
    d1 = np.stack((-6 * x + 6 * x**2, l * (1 - 4 * x + 3 * x**2),
                   6 * x - 6 * x**2, l * (3 * x**2 - 2 * x)), axis=1) / l
    d2 = np.stack((-6 + 12 * x, l * (-4 + 6 * x), 6 - 12 * x, l * (6 * x - 2)), axis=1) / l**2
    return s, d1, d2


def energies(q, v, *, length, n_elements, youngs_modulus, density, area, second_moment,
             gravity):
    """(kinetic, strain, gravity potential) [J] of a uniform straight 2D beam."""
    l = length / n_elements
    s, d1, d2 = _hermite(XI, l)
    nodes_q, nodes_v = q.reshape(-1, 2, 2), v.reshape(-1, 2, 2)
    kin = pot = strain = 0.0
    w = WEIGHT * l
    for e in range(n_elements):
        eq = nodes_q[e:e + 2].reshape(4, 2)  # r_a, r'_a, r_b, r'_b
        ev = nodes_v[e:e + 2].reshape(4, 2)
        r, r1, r2, rt = s @ eq, d1 @ eq, d2 @ eq, s @ ev
        kin += 0.5 * density * area * np.sum(w * np.sum(rt * rt, axis=1))
        pot -= density * area * np.sum(w * (r @ np.asarray(gravity)))
        norm2 = np.sum(r1 * r1, axis=1)
        eps = np.sqrt(norm2) - 1.0
        kappa = (r1[:, 0] * r2[:, 1] - r1[:, 1] * r2[:, 0]) / norm2
        strain += 0.5 * np.sum(w * (youngs_modulus * area * eps**2
                                    + youngs_modulus * second_moment * kappa**2))
    return kin, strain, pot
