"""Compiled discrete parts, torques and the linear algebra of the Newton loop.

The same laws as :mod:`ancf_model.system` (point masses, springs and
dampers), :func:`ancf_model.loads.torque_force` and
:mod:`ancf_model.solvers.linear` (the solve with a band Cholesky factor of
LAPACK's ``dpbtrf`` or a dense LU factor of ``getrf``), the band Cholesky
factorization itself (LAPACK's unblocked ``dpbtf2``, which ``dpbtrf`` runs for the
narrow bands of beams), and the support map ``T`` of :meth:`Model.reduce` /
:meth:`Model.lift`.  The dense LU of a matrix that is not positive definite stays in
scipy (:mod:`ancf_model.solvers.linear`), called back by the loop.
"""
import math

import numpy as np
from numba import njit

from .options import INLINE, JIT


@njit(**JIT)
def point_masses(dim, mass_nodes, masses, nodal, out):
    """``out[r_node] += m acc_node`` of each point mass (nodal rows ``[q | acc]``)."""
    for i in range(mass_nodes.size):
        row = 2 * mass_nodes[i]
        for c in range(dim):
            out[row * dim + c] += masses[i] * nodal[row, dim + c]


@njit(**JIT)
def springs(dim, sp_nodes, others, anchors, k, c, rest, d0, nodal, vrows, damped, out):
    """Spring and damper forces (system.parts_force): on the node, minus on the other."""
    d = np.empty(dim)
    unit = np.empty(dim)
    f = np.empty(dim)
    for s in range(sp_nodes.size):
        a, o = 2 * sp_nodes[s], 2 * others[s]
        ss = 0.0
        for x in range(dim):
            d[x] = nodal[a, x] - (anchors[s, x] if o < 0 else nodal[o, x])
            ss += d[x] * d[x]
        length = math.sqrt(ss)
        axial = not math.isnan(rest[s])
        along = 0.0
        for x in range(dim):
            unit[x] = d[x] / length if length > 0.0 else 0.0
            if axial:
                f[x] = (k[s] * (length - rest[s])) * unit[x]
            else:
                f[x] = k[s] * (d[x] - d0[s, x])
        if damped:
            vd = np.empty(dim)
            for x in range(dim):
                vd[x] = vrows[a, x] - (0.0 if o < 0 else vrows[o, x])
                along += unit[x] * vd[x]
            for x in range(dim):
                f[x] = f[x] + ((c[s] * along) * unit[x] if axial else c[s] * vd[x])
        for x in range(dim):
            out[a * dim + x] += f[x]
            if o >= 0:
                out[o * dim + x] -= f[x]


@njit(**JIT)
def torques(dim, torque, nodal, out, sign):
    """``out += sign Q_T``: generalized forces of nodal torques on the slopes (loads.py)."""
    n_nodes = torque.shape[0]
    for node in range(n_nodes):
        row = 2 * node + 1
        if dim == 2:
            t = torque[node, 0]
            if t == 0.0:
                continue
            sx, sy = nodal[row, 0], nodal[row, 1]
            g = sx * sx + sy * sy
            out[row * 2] += sign * (t * -sy / g)
            out[row * 2 + 1] += sign * (t * sx / g)
        else:
            t0, t1, t2 = torque[node, 0], torque[node, 1], torque[node, 2]
            if t0 == 0.0 and t1 == 0.0 and t2 == 0.0:
                continue
            s0, s1, s2 = nodal[row, 0], nodal[row, 1], nodal[row, 2]
            g = s0 * s0 + s1 * s1 + s2 * s2
            out[row * 3] += sign * ((t1 * s2 - t2 * s1) / g)
            out[row * 3 + 1] += sign * ((t2 * s0 - t0 * s2) / g)
            out[row * 3 + 2] += sign * ((t0 * s1 - t1 * s0) / g)


@njit(**JIT)
def reduce(free_rows, target, coef, r, z):
    """``z = T^T r`` (Model.reduce) into ``z`` (n_red,)."""
    z[:] = 0.0
    for row in free_rows:
        z[target[row]] += coef[row] * r[row]


@njit(**JIT)
def add_lifted(free_rows, target, coef, z, u):
    """``u += T z`` (Model.lift)."""
    for row in free_rows:
        u[row] += coef[row] * z[target[row]]


@njit(**JIT)
def band_cholesky(ab) -> bool:
    """``A = U^T U`` in place, ``A`` and ``U`` in LAPACK upper band storage (u + 1, n).

    The column order of LAPACK's ``dpbtf2`` (scale row ``j`` of ``U`` by ``1 / U_jj``,
    then the rank-one update of the trailing band, as ``dsyr``).  Returns False,
    leaving ``ab`` partly overwritten, when a pivot is not positive (or is nan): the
    matrix is not positive definite.
    """
    kd, n = ab.shape[0] - 1, ab.shape[1]
    for j in range(n):
        ajj = ab[kd, j]
        if not ajj > 0.0:
            return False
        ajj = math.sqrt(ajj)
        ab[kd, j] = ajj
        kn = min(kd, n - 1 - j)
        r = 1.0 / ajj
        for m in range(1, kn + 1):  # U[j, j + m] = A[j, j + m] / U[j, j]
            ab[kd - m, j + m] *= r
        for m2 in range(1, kn + 1):  # A[j+m1, j+m2] -= U[j, j+m1] U[j, j+m2], m1 <= m2
            t = -ab[kd - m2, j + m2]
            if t != 0.0:
                for m1 in range(1, m2 + 1):
                    ab[kd + m1 - m2, j + m2] += ab[kd - m1, j + m1] * t
    return True


@njit(**JIT)
def solve_table(c, w):
    """The table of :func:`band_solve` of the factor ``U`` in LAPACK upper band storage
    ``c`` (u + 1, n): ``w[0, j, m] = U[j, j + m]`` (row ``j``), ``w[1, j, m] =
    U[j - m, j]`` (column ``j``), zero outside ``U``, and ``w[:, j, 0] = 1 / U[j, j]``;
    ``w`` (2, n, u + 1)."""
    kd, n = c.shape[0] - 1, c.shape[1]
    for j in range(n):
        w[0, j, 0] = w[1, j, 0] = 1.0 / c[kd, j]
        for m in range(1, kd + 1):
            w[0, j, m] = c[kd - m, j + m] if j + m < n else 0.0
            w[1, j, m] = c[kd - m, j] if j >= m else 0.0


@njit(**INLINE)
def substitutions(w, b, kd):
    """:func:`band_solve` with the band ``kd`` a literal of the caller (unrolled loops)."""
    n = w.shape[1]
    for j in range(n):  # U^T y = b
        t = b[j] * w[0, j, 0]
        b[j] = t
        if j < n - kd:
            for m in range(1, kd + 1):
                b[j + m] -= w[0, j, m] * t
        else:
            for m in range(1, n - j):
                b[j + m] -= w[0, j, m] * t
    for j in range(n - 1, -1, -1):  # U x = y
        t = b[j] * w[1, j, 0]
        b[j] = t
        if j >= kd:
            for m in range(1, kd + 1):
                b[j - m] -= t * w[1, j, m]
        else:
            for m in range(1, j + 1):
                b[j - m] -= t * w[1, j, m]


@njit(**JIT)
def band_solve(w, b):
    """Solve ``U^T U x = b`` in place with the table ``w`` of :func:`solve_table`.

    Both substitutions send each new unknown on at once (the dependency chain: one
    multiply and one update per unknown) and multiply by the diagonal's reciprocals:
    within a few ulp of LAPACK's ``dpbtrs``, which divides.  The beams' bands (7 in
    2D, 11 in 3D) are compiled as literals.
    """
    kd = w.shape[2] - 1
    if kd == 7:
        substitutions(w, b, 7)
    elif kd == 11:
        substitutions(w, b, 11)
    else:
        substitutions(w, b, kd)


@njit(**JIT)
def lu_solve(lu, piv, b):
    """Solve ``A x = b`` in place with ``getrf``'s ``lu``, ``piv`` (scipy.linalg.lu_factor)."""
    n = b.size
    for i in range(n):
        p = piv[i]
        if p != i:
            b[i], b[p] = b[p], b[i]
    for i in range(n):
        t = b[i]
        for j in range(i):
            t -= lu[i, j] * b[j]
        b[i] = t
    for i in range(n - 1, -1, -1):
        t = b[i]
        for j in range(i + 1, n):
            t -= lu[i, j] * b[j]
        b[i] = t / lu[i, i]
