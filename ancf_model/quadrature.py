"""Gauss-Legendre quadrature on the unit interval.

Every beam element in this package is parametrised by ``xi`` in [0, 1]
(``x = xi * l`` along the element of reference length ``l``); rules returned
here integrate polynomials of degree ``2 n - 1`` exactly on that interval.
"""
from functools import lru_cache

import numpy as np


@lru_cache(maxsize=None)
def gauss_unit(n_points: int) -> tuple[np.ndarray, np.ndarray]:
    """Gauss-Legendre points and weights on [0, 1].

    Parameters
    ----------
    n_points : int
        Number of points, >= 1.

    Returns
    -------
    points, weights : ndarray, shape (n_points,)
        Abscissae in [0, 1] and weights summing to 1 (read-only arrays).
    """
    if int(n_points) != n_points or n_points < 1:
        raise ValueError(f"n_points must be a positive integer, got {n_points!r}")
    x, w = np.polynomial.legendre.leggauss(int(n_points))
    points, weights = 0.5 * (x + 1.0), 0.5 * w
    points.setflags(write=False)
    weights.setflags(write=False)
    return points, weights
