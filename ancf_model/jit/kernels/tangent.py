"""The compiled iteration matrix: element and spring blocks, reduced band assembly.

The same laws as the numpy path's tangent (:func:`ancf_model.system.stiffness_blocks`,
:func:`ancf_model.system.damping_blocks`: the element objects' ``energy(order=2)``
and ``damping(matrix=True)`` of :mod:`ancf_model.elements.beam2d`,
:mod:`ancf_model.elements.beam3d`, :mod:`ancf_model.elements.base`, and the spring
tangents of :mod:`ancf_model.system`), written per element and Gauss point; the
element matrices ``K_e = D^T h D`` (:func:`ancf_model.assembly.element_matrix`) and
the reduced band storage of :func:`ancf_model.assembly.banded` (the same sums in the
same order as its ``bincount``).  The numpy code stays the reference; the two agree
to round-off (tests/test_jit_tangent.py).
"""
import math

import numpy as np
from numba import njit

from numba.extending import overload

from . import plates
from .beams import ELASTIC_LINE, jacobian3d
from .options import INLINE, JIT


@njit(**INLINE)
def axial_terms(a, dim, strain, ge, he):
    """Axial strain, its gradient ``ge`` (dim,) and Hessian ``he`` (dim, dim) (base.py)."""
    g = 0.0
    for x in range(dim):
        g += a[x] * a[x]
    if strain == ELASTIC_LINE:
        nrm = math.sqrt(g)
        eps, f1, f2 = nrm - 1.0, 0.5 / nrm, -0.25 / (nrm * g)
    else:
        eps, f1, f2 = 0.5 * (g - 1.0), 0.5, 0.0
    for x in range(dim):
        ge[x] = 2.0 * f1 * a[x]
        for y in range(dim):
            he[x, y] = (2.0 * f1 if x == y else 0.0) + 4.0 * f2 * a[x] * a[y]
    return eps


@njit(**INLINE)
def bending2d(a, b, k0, strain, gw, hw):
    """``w = (k - k0)^2 / 2`` of beam2d: gradient ``gw`` (4,), Hessian ``hw`` (4, 4)."""
    p = 2.0 if strain == ELASTIC_LINE else 3.0
    g = a[0] * a[0] + a[1] * a[1]
    c = a[0] * b[1] - a[1] * b[0]
    h = g ** (-0.5 * p)
    h1 = -0.5 * p * h / g
    h2 = 0.5 * p * (0.5 * p + 1.0) * h / (g * g)
    dca = (b[1], -b[0])
    dcb = (-a[1], a[0])
    gk = (h * dca[0] + 2.0 * c * h1 * a[0], h * dca[1] + 2.0 * c * h1 * a[1],
          h * dcb[0], h * dcb[1])
    dk = c * h - k0
    for i in range(4):
        for j in range(4):
            hw[i, j] = 0.0
    for i in range(2):
        for j in range(2):
            hw[i, j] = (2.0 * h1 * (a[i] * dca[j] + dca[i] * a[j])
                        + (2.0 * c * h1 if i == j else 0.0) + 4.0 * c * h2 * a[i] * a[j])
            hab = h * (1.0 if (i, j) == (0, 1) else -1.0 if (i, j) == (1, 0) else 0.0)
            hw[i, 2 + j] = hab + 2.0 * h1 * a[i] * dcb[j]
            hw[2 + j, i] = hw[i, 2 + j]
    for i in range(4):
        gw[i] = dk * gk[i]
        for j in range(4):
            hw[i, j] = gk[i] * gk[j] + dk * hw[i, j]


@njit(**INLINE)
def curvature_squared(a, b, strain, gk, hk):
    """``K2 = |r' x r''|^2 / |r'|^(2p)`` of beam3d, gradient ``gk`` (6,), Hessian ``hk``."""
    p = 2.0 if strain == ELASTIC_LINE else 3.0
    g = a[0] * a[0] + a[1] * a[1] + a[2] * a[2]
    beta = b[0] * b[0] + b[1] * b[1] + b[2] * b[2]
    d = a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
    gp = g ** (-p)
    f_g = (1 - p) * beta * gp + p * d * d * gp / g
    f_b, f_d = g * gp, -2.0 * d * gp
    f_gg = -p * (1 - p) * beta * gp / g - p * (p + 1) * d * d * gp / (g * g)
    f_gb, f_gd, f_dd = (1 - p) * gp, 2.0 * p * d * gp / g, -2.0 * gp
    dg, db_, dd = np.zeros(6), np.zeros(6), np.empty(6)
    for x in range(3):
        dg[x], db_[3 + x], dd[x], dd[3 + x] = 2.0 * a[x], 2.0 * b[x], b[x], a[x]
    for i in range(6):
        gk[i] = f_g * dg[i] + f_b * db_[i] + f_d * dd[i]
        for j in range(6):
            e = 0.0
            if i == j:
                e = 2.0 * f_g if i < 3 else 2.0 * f_b
            elif i % 3 == j % 3:
                e = f_d
            hk[i, j] = e + (f_gg * (dg[i] * dg[j]) + f_gb * (dg[i] * db_[j] + db_[i] * dg[j])
                            + f_gd * (dg[i] * dd[j] + dd[i] * dg[j]) + f_dd * (dd[i] * dd[j]))
    return beta * g * gp - d * d * gp


@njit(**INLINE)
def bending3d(a, b, k0, strain, gw, hw):
    """``w = (|k| - k0)^2 / 2`` of beam3d: gradient ``gw`` (6,), Hessian ``hw`` (6, 6)."""
    k2 = curvature_squared(a, b, strain, gw, hw)
    psi1, psi2 = 1.0, 0.0
    if k0 != 0.0:
        root = math.sqrt(k2)
        psi1, psi2 = 1.0 - k0 / root, 0.5 * k0 / (root * root * root)
    for i in range(6):
        for j in range(6):
            hw[i, j] = 0.5 * (psi2 * (gw[i] * gw[j]) + psi1 * hw[i, j])
    for i in range(6):
        gw[i] = 0.5 * psi1 * gw[i]


@njit(**INLINE)
def point_hessian(dim, strain, x, con, el, g, n, hp, gw, ge, he):
    """Weighted Hessian ``hp`` (2 dim, 2 dim) of the energy at Gauss point ``g`` w.r.t.
    ``(r', r'')`` (BeamElement.energy, order 2); ``x`` = ``G @ e`` (2 n, dim)."""
    a, b = x[g], x[n + g]
    if dim == 2:
        bending2d(a, b, con[7, el, g], strain, gw, hp)
    else:
        bending3d(a, b, con[7, el, g], strain, gw, hp)
    ei_w, ea_w = 0.5 * con[1, el, g], con[0, el, g]  # ei_w2 / 2: exactly ei_w
    de = axial_terms(a, dim, strain, ge, he) - con[6, el, g]
    for i in range(2 * dim):
        for j in range(2 * dim):
            hp[i, j] = ei_w * hp[i, j]
    for i in range(dim):
        for j in range(dim):
            hp[i, j] += ea_w * (ge[i] * ge[j] + de * he[i, j])


@njit(**INLINE)
def point_damping(dim, strain, x, con, el, g, n, hp, jac, ge):
    """Weighted point matrix ``hp`` of ``C`` (BeamElement.damping, matrix=True)."""
    a, b = x[g], x[n + g]
    p = 2.0 if strain == ELASTIC_LINE else 3.0
    gg = 0.0
    for c in range(dim):
        gg += a[c] * a[c]
    fe = 2.0 * (0.5 / math.sqrt(gg)) if strain == ELASTIC_LINE else 1.0
    h = gg ** (-0.5 * p)
    h1 = -0.5 * p * h / gg
    nc = 1 if dim == 2 else 3
    if dim == 2:
        c = a[0] * b[1] - a[1] * b[0]
        jac[0, 0], jac[0, 1] = h * b[1] + 2.0 * c * h1 * a[0], h * -b[0] + 2.0 * c * h1 * a[1]
        jac[0, 2], jac[0, 3] = h * -a[1], h * a[0]
    else:
        jacobian3d(a, b, h, h1, jac)
    for c in range(dim):
        ge[c] = fe * a[c]
    mu_ea, mu_ei = con[4, el, g], con[5, el, g]
    for i in range(2 * dim):
        for j in range(2 * dim):
            s = 0.0
            for k in range(nc):
                s += jac[k, i] * jac[k, j]
            hp[i, j] = mu_ei * s + (mu_ea * (ge[i] * ge[j]) if i < dim and j < dim else 0.0)


@njit(**INLINE)
def element_matrix(G, el, n, dim, hp, g, t, out):
    """``out[i x, j y] += sum_p D[g, p, i] sum_q hp[p x, q y] D[g, q, j]`` at Gauss point
    ``g`` (``D[g, p] = G[el, p n + g]``, p: r' or r''): assembly.element_matrix's sum,
    contracted over ``q`` first into ``t`` (2 dim, 4 dim)."""
    for px in range(2 * dim):
        for j in range(4):
            d0, d1 = G[el, g, j], G[el, n + g, j]
            for y in range(dim):
                t[px, j * dim + y] = hp[px, y] * d0 + hp[px, dim + y] * d1
    for i in range(4):
        d0, d1 = G[el, g, i], G[el, n + g, i]
        for x in range(dim):
            for col in range(4 * dim):
                out[i * dim + x, col] += d0 * t[x, col] + d1 * t[dim + x, col]


@njit(**JIT)
def element_blocks(dim, strain, n, G, index, con, nodal, damping, blocks):
    """Stiffness (``damping`` False) or damping blocks of every element into ``blocks``
    (n_blocks, 4 dim, 4 dim; the elements' first), at the rows ``nodal[:, :dim]``."""
    x = np.empty((2 * n, dim))
    e = np.empty((4, dim))
    hp = np.empty((2 * dim, 2 * dim))
    he = np.empty((dim, dim))
    jac = np.empty((3, 2 * dim))
    gw, ge = np.empty(2 * dim), np.empty(dim)
    t = np.empty((2 * dim, 4 * dim))
    for el in range(G.shape[0]):
        for j in range(4):
            for c in range(dim):
                e[j, c] = nodal[index[el, j], c]
        for r in range(2 * n):
            for c in range(dim):
                s = 0.0
                for j in range(4):
                    s += G[el, r, j] * e[j, c]
                x[r, c] = s
        ke = blocks[el]
        ke[:, :] = 0.0
        for g in range(n):
            if damping:
                point_damping(dim, strain, x, con, el, g, n, hp, jac, ge)
            else:
                point_hessian(dim, strain, x, con, el, g, n, hp, gw, ge, he)
            element_matrix(G, el, n, dim, hp, g, t, ke)


def matrices(dim, strain, n, G, index, con, nodal, damping, blocks):
    """Element blocks of :func:`element_blocks` (beams) or :func:`plates.blocks`, chosen
    by the constants' shape when numba compiles the caller (see :mod:`.elements`)."""
    raise NotImplementedError("compiled code only")


@overload(matrices, jit_options=JIT)
def _matrices(dim, strain, n, G, index, con, nodal, damping, blocks):
    if con.ndim == 3:
        def beam(dim, strain, n, G, index, con, nodal, damping, blocks):
            element_blocks(dim, strain, n, G, index, con, nodal, damping, blocks)
        return beam

    def plate(dim, strain, n, G, index, con, nodal, damping, blocks):
        plates.blocks(G, index, con, nodal, damping, blocks)
    return plate


@njit(**JIT)
def spring_blocks(dim, n_masses, sp_nodes, others, anchors, k, c, rest, nodal, damping,
                  blocks):
    """Tangent (or, with ``damping``, damper) blocks of the springs (system.py) into
    ``blocks[n_elements + n_masses + s]``; the point masses' blocks are zero."""
    first = blocks.shape[0] - sp_nodes.size
    for b in range(first - n_masses, first):
        blocks[b, :, :] = 0.0
    m = np.empty((dim, dim))
    for s in range(sp_nodes.size):
        a, o = 2 * sp_nodes[s], 2 * others[s]
        ss, d = 0.0, np.empty(dim)
        for x in range(dim):
            d[x] = nodal[a, x] - (anchors[s, x] if o < 0 else nodal[o, x])
            ss += d[x] * d[x]
        length = math.sqrt(ss)
        axial = not math.isnan(rest[s])
        ratio = (length - rest[s]) / length if length > 0.0 else 1.0
        for x in range(dim):
            for y in range(dim):
                ux = d[x] / length if length > 0.0 else 0.0
                uy = d[y] / length if length > 0.0 else 0.0
                ee, eye = ux * uy, 1.0 if x == y else 0.0
                if damping:
                    m[x, y] = (ee if axial else eye) * c[s]
                else:
                    m[x, y] = k[s] * (ee + ratio * (eye - ee)) if axial else k[s] * eye
        blk = blocks[first + s]
        blk[:, :] = 0.0
        for x in range(dim):
            for y in range(dim):
                blk[x, y] = m[x, y]
                if o >= 0:
                    blk[dim + x, dim + y] = m[x, y]
                    blk[x, dim + y] = -m[x, y]
                    blk[dim + x, y] = -m[x, y]


@njit(**JIT)
def banded(blocks, sel, coef, flat, ab):
    """``ab`` (u + 1, n_red): reduced band storage of ``blocks`` (assembly.banded; ``sel``,
    ``coef``, ``flat``: the pattern's band entries), summed in the order of its bincount."""
    src, dst = blocks.ravel(), ab.ravel()
    dst[:] = 0.0
    for m in range(sel.size):
        dst[flat[m]] += src[sel[m]] * coef[m]


@njit(**JIT)
def reduced_blocks(law, elem, prt, tan, nodal, damping, out):
    """The reduced band ``out`` of the stiffness (or damping) blocks at ``nodal``'s rows
    (``law``: dimension, strain model, Gauss points, element damping, any damping)."""
    dim, strain, n = law[0], law[1], law[2]
    G, index, con = elem[1], elem[2], elem[4]
    blocks = tan[4]
    if not damping or law[3] != 0:
        matrices(dim, strain, n, G, index, con, nodal, damping, blocks)
    else:
        blocks[:G.shape[0]] = 0.0
    if blocks.shape[0] > G.shape[0]:
        mass_nodes, sp_nodes, others, anchors = prt[0], prt[2], prt[3], prt[4]
        spring_blocks(dim, mass_nodes.size, sp_nodes, others, anchors, prt[5], prt[6],
                      prt[7], nodal, damping, blocks)
    banded(blocks, tan[1], tan[2], tan[3], out)


@njit(**JIT)
def iteration_matrix(law, fcfg, h, elem, prt, tan, nodal, ab) -> bool:
    """``ab``: the band of ``(1 - am)/(beta h^2) M + (1 - af) (K + gamma/(beta h) C)`` at
    ``nodal``'s rows, as GeneralizedAlpha._iteration_factor sums it; False if not finite.
    ``law`` as in :func:`reduced_blocks`, ``fcfg[:4] = (am, af, gamma, beta)``;
    ``tan = (mass band, band sel, coef, flat, blocks, K band, C band, ...)``."""
    am, af, gamma, beta = fcfg[0], fcfg[1], fcfg[2], fcfg[3]
    mass, kband, cband = tan[0], tan[5], tan[6]
    reduced_blocks(law, elem, prt, tan, nodal, False, kband)
    c_m, c_k = (1.0 - am) / (beta * h * h), 1.0 - af
    for r in range(ab.shape[0]):
        for j in range(ab.shape[1]):
            ab[r, j] = c_m * mass[r, j] + c_k * kband[r, j]
    if law[4] != 0:
        reduced_blocks(law, elem, prt, tan, nodal, True, cband)
        c_c = (1.0 - af) * gamma / (beta * h)
        for r in range(ab.shape[0]):
            for j in range(ab.shape[1]):
                ab[r, j] = ab[r, j] + c_c * cband[r, j]
    for r in range(ab.shape[0]):
        for j in range(ab.shape[1]):
            if not math.isfinite(ab[r, j]):
                return False
    return True
