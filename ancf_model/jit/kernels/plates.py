"""Compiled kernels of the Kirchhoff plate elements (``plate48``, ``plate36``, ``triangle27``).

The same point law as :mod:`ancf_model.elements.kirchhoff` and
:class:`ancf_model.elements.plate.PlateElement` (``energy`` of order 1 and 2,
``damping``), written for one element and Gauss point at a time: the membrane
strains ``c`` and bending strains ``k`` of the 15 kinematic quantities
``y = (r_x, r_y, r_xx, r_xy, r_yy)`` at a point, their gradients, the
Hessian of the energy density, and the element sums ``G^T`` (forces) and
``G^T H G`` (matrices).  One kernel serves the three elements: they differ only
in their tables ``G`` (n_elements, 5 n, m) (rows ``v n + g``: quantity ``v`` at
point ``g``; ``m`` shape functions) and element mass matrices.  The numpy kernels
stay the reference; the two agree to round-off (tests/test_jit_plates.py).

``con`` (n_elements, n, N_ROWS, 3) holds the law's constants per point
(:meth:`PlateElement.constants`, the reference strains of the model): rows
``DM:DM+3`` ``D_m w``, ``DB:DB+3`` ``D_b w``, ``MU_DM``, ``MU_DB`` the same
times the damping time, ``EPS0`` the reference ``c0``, ``K0`` the reference
``k0``.
"""
import math

import numpy as np
from numba import njit

from .beams import points
from .options import INLINE, JIT

#: rows of the constants (see the module docstring)
DM, DB, MU_DM, MU_DB, EPS0, K0 = 0, 3, 6, 9, 12, 13
N_ROWS = 14
#: bending component i: its second-derivative quantity and factor (K_xx, K_yy, 2 K_xy)
_SLOT, _FACTOR = (2, 4, 3), (1.0, 1.0, 2.0)


@njit(**INLINE)
def cross(u, v, out):
    out[0] = u[1] * v[2] - u[2] * v[1]
    out[1] = u[2] * v[0] - u[0] * v[2]
    out[2] = u[0] * v[1] - u[1] * v[0]


@njit(**INLINE)
def strains(x, g, n, pc, gm, gk, kin):
    """Strains minus the reference at point ``g`` into ``kin[0]`` (c) and ``kin[1]`` (k),
    gradients ``gm``, ``gk`` (3, 15) (kirchhoff.membrane, kirchhoff.bending); ``kin[2]``
    the unit normal, ``kin[3:6]`` the ``g_i = dk_i/dm``; returns ``|r_x x r_y|``."""
    a1, a2 = x[g], x[n + g]
    m = kin[2]
    cross(a1, a2, m)
    norm = math.sqrt(m[0] * m[0] + m[1] * m[1] + m[2] * m[2])
    gm[:, :] = 0.0
    gk[:, :] = 0.0
    c1 = c2 = c12 = 0.0
    for d in range(3):
        m[d] = m[d] / norm
        c1 += a1[d] * a1[d]
        c2 += a2[d] * a2[d]
        c12 += a1[d] * a2[d]
        gm[0, d], gm[1, 3 + d], gm[2, d], gm[2, 3 + d] = a1[d], a2[d], a2[d], a1[d]
    kin[0, 0] = 0.5 * c1 - pc[EPS0, 0]
    kin[0, 1] = 0.5 * c2 - pc[EPS0, 1]
    kin[0, 2] = 0.5 * (2.0 * c12) - pc[EPS0, 2]
    for i in range(3):
        b, f = x[_SLOT[i] * n + g], _FACTOR[i]
        k = 0.0
        for d in range(3):
            k += m[d] * (f * b[d])
        kin[1, i] = k - pc[K0, i]
        gi = kin[3 + i]
        for d in range(3):
            gi[d] = (f * b[d] - k * m[d]) / norm
        cross(a2, gi, gk[i, 0:3])
        cross(gi, a1, gk[i, 3:6])
        for d in range(3):
            gk[i, 3 * _SLOT[i] + d] = f * m[d]
    return norm


@njit(**INLINE)
def stresses(pc, row, strain, s):
    """``s = D strain`` with ``D`` the rows ``row:row+3`` of the point constants."""
    for i in range(3):
        s[i] = pc[row + i, 0] * strain[0] + pc[row + i, 1] * strain[1] \
            + pc[row + i, 2] * strain[2]


@njit(**INLINE)
def gradient(sc, gm, sk, gk, x, g, n, st):
    """``sc^T gm + sk^T gk`` as the force stack rows ``v n + g`` of ``st`` (5 n, 3)."""
    for v in range(5):
        for d in range(3):
            j = 3 * v + d
            st[v * n + g, d] = (sc[0] * gm[0, j] + sc[1] * gm[1, j] + sc[2] * gm[2, j]) \
                + (sk[0] * gk[0, j] + sk[1] * gk[1, j] + sk[2] * gk[2, j])


@njit(**INLINE)
def add_force(G, dof_index, el, st, out):
    """``out[dofs] += G[el]^T st`` (the element force at its DOFs)."""
    nr, m = G.shape[1], G.shape[2]
    for j in range(m):
        for d in range(3):
            s = 0.0
            for r in range(nr):
                s += G[el, r, j] * st[r, d]
            out[dof_index[el, 3 * j + d]] += s


@njit(**JIT)
def force(G, index, dof_index, con, mass, nodal, out):
    """``out += M acc + dU/dq`` of every element, nodal rows ``[q | acc]`` (n_rows, 6);
    ``mass`` (n_elements, m, m) the element mass matrices of one component."""
    ne, nr, m = G.shape[0], G.shape[1], G.shape[2]
    n = nr // 5
    x, st, e = np.empty((nr, 3)), np.empty((nr, 3)), np.empty((m, 3))
    gm, gk, kin = np.empty((3, 15)), np.empty((3, 15)), np.empty((6, 3))
    sc, sk = np.empty(3), np.empty(3)
    for el in range(ne):
        points(G, index, nodal, el, 0, 3, e, x)
        for g in range(n):
            pc = con[el, g]
            strains(x, g, n, pc, gm, gk, kin)
            stresses(pc, DM, kin[0], sc)
            stresses(pc, DB, kin[1], sk)
            gradient(sc, gm, sk, gk, x, g, n, st)
        add_force(G, dof_index, el, st, out)
        for j in range(m):  # the inertia M_e acc_e
            for d in range(3):
                s = 0.0
                for k in range(m):
                    s += mass[el, j, k] * nodal[index[el, k], 3 + d]
                out[dof_index[el, 3 * j + d]] += s


@njit(**JIT)
def damping_force(G, index, dof_index, con, nodal, vrows, out):
    """``out += C(q) v`` of every element (``nodal[:, :3]`` = q rows, ``vrows`` = v rows):
    the Kelvin-Voigt stresses of the strain rates ``c_dot = gm y_dot``, ``k_dot = gk y_dot``."""
    ne, nr, m = G.shape[0], G.shape[1], G.shape[2]
    n = nr // 5
    x, xv, st, e = np.empty((nr, 3)), np.empty((nr, 3)), np.empty((nr, 3)), np.empty((m, 3))
    gm, gk, kin = np.empty((3, 15)), np.empty((3, 15)), np.empty((6, 3))
    sc, sk, rc, rk = np.empty(3), np.empty(3), np.empty(3), np.empty(3)
    for el in range(ne):
        points(G, index, nodal, el, 0, 3, e, x)
        points(G, index, vrows, el, 0, 3, e, xv)
        for g in range(n):
            pc = con[el, g]
            strains(x, g, n, pc, gm, gk, kin)
            for i in range(3):
                rc[i] = rk[i] = 0.0
                for v in range(5):
                    for d in range(3):
                        rc[i] += gm[i, 3 * v + d] * xv[v * n + g, d]
                        rk[i] += gk[i, 3 * v + d] * xv[v * n + g, d]
            stresses(pc, MU_DM, rc, sc)
            stresses(pc, MU_DB, rk, sk)
            gradient(sc, gm, sk, gk, x, g, n, st)
        add_force(G, dof_index, el, st, out)


@njit(**INLINE)
def sandwich(gm, pc, row, hp):
    """``hp += gm^T D gm`` with ``D`` the rows ``row:row+3`` of the point constants."""
    for i in range(15):
        for j in range(15):
            s = 0.0
            for a in range(3):
                t = pc[row + a, 0] * gm[0, j] + pc[row + a, 1] * gm[1, j] \
                    + pc[row + a, 2] * gm[2, j]
                s += gm[a, i] * t
            hp[i, j] += s


@njit(**INLINE)
def bending_hessian(x, g, n, norm, sk, kin, hp, w):
    """``hp += sum_i sk_i d2k_i/dy2`` (kirchhoff.bending, order 2); ``w`` (6, 6) scratch."""
    a1, a2, nv = x[g], x[n + g], kin[2]
    wb, wg = np.zeros(3), np.zeros(3)
    for i in range(3):
        b, f = x[_SLOT[i] * n + g], _FACTOR[i]
        for d in range(3):
            wb[d] += sk[i] * (f * b[d])
            wg[d] += sk[i] * kin[3 + i, d]
    wk = nv[0] * wb[0] + nv[1] * wb[1] + nv[2] * wb[2]  # sum_i sk_i k_i (with reference)
    # jac (3, 6) = [-[a2]x, [a1]x]: d m / d(a1, a2)
    jac = np.zeros((3, 6))
    for (i, j, l) in ((0, 1, 2), (1, 2, 0), (2, 0, 1)):  # [v]x: (i, j) -> -v_l, (j, i) -> v_l
        jac[i, j], jac[j, i] = a2[l], -a2[l]
        jac[i, 3 + j], jac[j, 3 + i] = -a1[l], a1[l]
    n2 = norm * norm
    hm = np.empty((3, 3))
    for i in range(3):
        for j in range(3):
            hm[i, j] = (-(nv[i] * wb[j]) - nv[j] * wb[i]
                        + wk * (3.0 * (nv[i] * nv[j]) - (1.0 if i == j else 0.0))) / n2
    t = np.empty((3, 6))
    for i in range(3):
        for j in range(6):
            t[i, j] = hm[i, 0] * jac[0, j] + hm[i, 1] * jac[1, j] + hm[i, 2] * jac[2, j]
    for i in range(6):
        for j in range(6):
            hp[i, j] += jac[0, i] * t[0, j] + jac[1, i] * t[1, j] + jac[2, i] * t[2, j]
    for (i, j, l) in ((0, 1, 2), (1, 2, 0), (2, 0, 1)):  # - [wg]x between r_x and r_y
        hp[i, 3 + j] += wg[l]
        hp[j, 3 + i] -= wg[l]
        hp[3 + j, i] += wg[l]
        hp[3 + i, j] -= wg[l]
    for i in range(3):  # dn/d(r_x, r_y) = (I - n n^T) / |m| jac, times f_i sk_i
        for j in range(6):
            s = 0.0
            for l in range(3):
                s += ((1.0 if i == l else 0.0) - nv[i] * nv[l]) / norm * jac[l, j]
            w[i, j] = s
    for c in range(3):
        fw, row = _FACTOR[c] * sk[c], 3 * _SLOT[c]
        for i in range(3):
            for j in range(6):
                hp[row + i, j] += fw * w[i, j]
                hp[j, row + i] += fw * w[i, j]


@njit(**INLINE)
def point_matrix(x, g, n, pc, damping, gm, gk, kin, sc, sk, hp, w):
    """Weighted point matrix ``hp`` (15, 15): the energy's Hessian (PlateElement.energy,
    order 2), or with ``damping`` the point matrix of ``C`` (PlateElement.damping)."""
    norm = strains(x, g, n, pc, gm, gk, kin)
    hp[:, :] = 0.0
    if damping:
        sandwich(gm, pc, MU_DM, hp)
        sandwich(gk, pc, MU_DB, hp)
        return
    sandwich(gm, pc, DM, hp)
    sandwich(gk, pc, DB, hp)
    stresses(pc, DM, kin[0], sc)
    stresses(pc, DB, kin[1], sk)
    for d in range(3):  # sum_i sc_i d2c_i/dy2
        hp[d, d] += sc[0]
        hp[3 + d, 3 + d] += sc[1]
        hp[d, 3 + d] += sc[2]
        hp[3 + d, d] += sc[2]
    bending_hessian(x, g, n, norm, sk, kin, hp, w)


@njit(**JIT)
def blocks(G, index, con, nodal, damping, out):
    """Stiffness (``damping`` False) or damping matrices of every element into ``out``
    (n_blocks, 3 m, 3 m; the elements' first) at the rows ``nodal[:, :3]``:
    ``K_e = sum_g D_g^T hp_g D_g`` with ``D_g[v, j] = G[el, v n + g, j]``."""
    ne, nr, m = G.shape[0], G.shape[1], G.shape[2]
    n = nr // 5
    x, e = np.empty((nr, 3)), np.empty((m, 3))
    gm, gk, kin = np.empty((3, 15)), np.empty((3, 15)), np.empty((6, 3))
    sc, sk, hp, w = np.empty(3), np.empty(3), np.empty((15, 15)), np.empty((3, 6))
    t = np.empty((15, 3 * m))
    for el in range(ne):
        points(G, index, nodal, el, 0, 3, e, x)
        ke = out[el]
        ke[:, :] = 0.0
        for g in range(n):
            point_matrix(x, g, n, con[el, g], damping, gm, gk, kin, sc, sk, hp, w)
            for p in range(15):  # t = hp D (15, 3 m)
                for j in range(m):
                    for d in range(3):
                        s = 0.0
                        for u in range(5):
                            s += hp[p, 3 * u + d] * G[el, u * n + g, j]
                        t[p, 3 * j + d] = s
            for i in range(m):  # ke += D^T t
                for d in range(3):
                    for col in range(3 * m):
                        s = 0.0
                        for v in range(5):
                            s += G[el, v * n + g, i] * t[3 * v + d, col]
                        ke[3 * i + d, col] += s


@njit(**JIT)
def pressure_force(G, index, dof_index, sw, pressure, nodal, out, sign):
    """``out += sign f_p``: the follower pressure's force ``int p S^T (r_x x r_y) dA``
    (plate_loads.pressure_force) at the rows ``nodal[:, :3]``; ``sw`` (n_elements, n, m)
    the shape functions times the parameter weights."""
    if pressure == 0.0:
        return
    ne, m = G.shape[0], G.shape[2]
    n = G.shape[1] // 5
    e, a, nv, fe = np.empty((m, 3)), np.empty((2, 3)), np.empty(3), np.empty((m, 3))
    for el in range(ne):
        for j in range(m):
            for d in range(3):
                e[j, d] = nodal[index[el, j], d]
        fe[:, :] = 0.0
        for g in range(n):
            for v in range(2):
                for d in range(3):
                    s = 0.0
                    for j in range(m):
                        s += G[el, v * n + g, j] * e[j, d]
                    a[v, d] = s
            cross(a[0], a[1], nv)
            for j in range(m):
                for d in range(3):
                    fe[j, d] += sw[el, g, j] * (pressure * nv[d])
        for j in range(m):
            for d in range(3):
                out[dof_index[el, 3 * j + d]] += sign * fe[j, d]
