"""Compiled kernels of the beam element objects (``beam2d``, ``beam3d``).

The same point laws as :mod:`ancf_model.elements.beam2d`,
:mod:`ancf_model.elements.beam3d` and :meth:`BeamElement.damping`, written
for one element at a time (loops over the Gauss points instead of arrays
over all of them): the fused force ``M acc + dU/dq`` (``hot_stack``) and
the Kelvin-Voigt damping force.  Each kernel adds the element force
``G^T stack`` into the global vector at the element's DOFs, in element
order, as :func:`ancf_model.assembly.scatter` sums.  The inertia is the
element mass matrix's ``M_e acc_e`` (the same quadrature as ``hot_stack``'s
inertia rows, summed in another order).  The numpy kernels stay the
reference; the two agree to round-off (tests/test_jit.py).

``con`` (8, n_elements, n_gauss) holds the law's constants of
:meth:`BeamElement.constants` in the order of :data:`CONSTANTS`.
"""
import math

import numpy as np
from numba import njit

from .options import INLINE, JIT

#: rows of the constants array ``con`` (keys of BeamElement.constants, then eps0, k0)
CONSTANTS = ("ea_w", "ei_w2", "ea_w_one_eps0", "rho_a_w", "mu_ea_w", "mu_ei_w", "eps0", "k0")
ELASTIC_LINE, GREEN = 0, 1
#: the beams' Gauss points (``elements.base.N_GAUSS_AXIAL``): compiled with it a literal
N_GAUSS = 5


@njit(**INLINE)
def points(table, index, nodal, el, col, width, e, x):
    """``x[r, c] = sum_j table[el, r, j] nodal[index[el, j], col + c]`` (c < width).

    ``e`` (n_vectors_e, >= width) is scratch for the gathered nodal vectors.
    """
    nr, nv = table.shape[1], table.shape[2]
    for j in range(nv):
        row = index[el, j]
        for c in range(width):
            e[j, c] = nodal[row, col + c]
    for r in range(nr):
        for c in range(width):
            s = 0.0
            for j in range(nv):
                s += table[el, r, j] * e[j, c]
            x[r, c] = s


@njit(**INLINE)
def add_force(table, dof_index, el, stack, dim, out):
    """``out[dofs] += table[el]^T stack`` (the element force at its DOFs)."""
    nr = table.shape[1]
    for j in range(4):  # beams: 4 nodal vectors per element
        for c in range(dim):
            s = 0.0
            for r in range(nr):
                s += table[el, r, j] * stack[r, c]
            out[dof_index[el, j * dim + c]] += s


@njit(**INLINE)
def stack2d(x, con, el, n, strain, curved, st):
    """Point stack of ``dU/dq`` of one planar element (beam2d.hot_stack, the rows ``r'``
    and ``r''``; the inertia is the element mass's, see :func:`fused_force`)."""
    for g in range(n):
        ax, ay, bx, by = x[g, 0], x[g, 1], x[n + g, 0], x[n + g, 1]
        norm = math.sqrt(ax * ax + ay * ay)  # numpy: hypot (|a| of a complex), 1 ulp apart
        g2 = norm * norm
        c = ax * by - ay * bx
        ei_w2, k0 = con[1, el, g], con[7, el, g]
        if strain == ELASTIC_LINE:
            axial = con[0, el, g] - con[2, el, g] / norm
            k = c / g2
            s2 = (ei_w2 * (k - k0) if curved else ei_w2 * k) / g2
            axial -= s2 * k
        else:
            axial = con[0, el, g] * (0.5 * g2 - 0.5 - con[6, el, g])
            gn = g2 * norm
            k = c / gn
            s2 = (ei_w2 * (k - k0) if curved else ei_w2 * k) / gn
            axial -= 1.5 * s2 * c / g2
        st[g, 0] = axial * ax + 0.5 * (s2 * by)
        st[g, 1] = axial * ay - 0.5 * (s2 * bx)
        half = 0.5 * s2
        st[n + g, 0] = -(half * ay)
        st[n + g, 1] = half * ax


@njit(**INLINE)
def inverse_power(g, strain):
    """``g ** -(p / 2)`` of the curvature's norm power ``p`` (2: elastic line, 3: Green)
    without ``pow`` (a few times slower): within 2 ulp of numpy's power."""
    return 1.0 / g if strain == ELASTIC_LINE else 1.0 / (g * math.sqrt(g))


@njit(**INLINE)
def axial3d(ax, ay, az, strain):
    """Axial strain and the factor of its gradient ``grad = f a`` (base.axial_strain)."""
    g = ax * ax + ay * ay + az * az
    if strain == ELASTIC_LINE:
        nrm = math.sqrt(g)
        return nrm - 1.0, 2.0 * (0.5 / nrm)
    return 0.5 * (g - 1.0), 1.0


@njit(**INLINE)
def stack3d(x, con, el, n, strain, st):
    """Point stack of ``dU/dq`` of one spatial element (beam3d.hot_stack, rows ``r'``,
    ``r''``)."""
    p = 2.0 if strain == ELASTIC_LINE else 3.0
    for gq in range(n):
        a, b = x[gq, :3], x[n + gq, :3]
        eps, fe = axial3d(a[0], a[1], a[2], strain)
        g = a[0] * a[0] + a[1] * a[1] + a[2] * a[2]
        beta = b[0] * b[0] + b[1] * b[1] + b[2] * b[2]
        d = a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
        h = inverse_power(g, strain)
        gp = h * h  # g ** -p
        k0 = con[7, el, gq]
        psi1 = 1.0
        if k0 != 0.0:
            psi1 = 1.0 - k0 / math.sqrt(beta * g * gp - d * d * gp)
        f_g = (1 - p) * beta * gp + p * d * d * gp / g
        f_b = g * gp
        f_d = -2.0 * d * gp
        w = 0.5 * con[1, el, gq] * (0.5 * psi1)
        axial = con[0, el, gq] * (eps - con[6, el, gq])
        for c in range(3):
            st[gq, c] = axial * (fe * a[c]) + w * (f_g * (2.0 * a[c]) + f_d * b[c])
            st[n + gq, c] = w * (f_b * (2.0 * b[c]) + f_d * a[c])


@njit(**INLINE)
def damp2d(x, xv, con, el, n, strain, st):
    """Point stack of the Kelvin-Voigt force of one planar element (BeamElement.damping)."""
    p = 2.0 if strain == ELASTIC_LINE else 3.0
    for g in range(n):
        ax, ay, bx, by = x[g, 0], x[g, 1], x[n + g, 0], x[n + g, 1]
        gg = ax * ax + ay * ay
        fe = 2.0 * (0.5 / math.sqrt(gg)) if strain == ELASTIC_LINE else 1.0
        h = inverse_power(gg, strain)
        h1 = -0.5 * p * h / gg
        c = ax * by - ay * bx
        k = (h * by + 2.0 * c * h1 * ax, h * -bx + 2.0 * c * h1 * ay, h * -ay, h * ax)
        va, vb = xv[g], xv[n + g]
        e_dot = fe * ax * va[0] + fe * ay * va[1]
        k_dot = k[0] * va[0] + k[1] * va[1] + k[2] * vb[0] + k[3] * vb[1]
        axial = con[4, el, g] * e_dot
        w = con[5, el, g] * k_dot
        st[g, 0] = axial * (fe * ax) + w * k[0]
        st[g, 1] = axial * (fe * ay) + w * k[1]
        st[n + g, 0] = w * k[2]
        st[n + g, 1] = w * k[3]


@njit(**INLINE)
def jacobian3d(a, b, h, h1, jac):
    """``jac`` (3, 6): the curvature vector's Jacobian w.r.t. ``(r', r'')``
    (beam3d.curvature_gradient), ``h = |a|^-p``, ``h1 = dh / d(a.a)``."""
    cr = (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])
    for i in range(3):
        for j in range(3):
            jac[i, j] = 2.0 * h1 * cr[i] * a[j]
            jac[i, 3 + j] = 0.0
    for (i, j, m) in ((0, 1, 2), (1, 2, 0), (2, 0, 1)):  # [v]x: (i, j) -> -v_m
        jac[i, j] -= h * -b[m]
        jac[j, i] -= h * b[m]
        jac[i, 3 + j] = h * -a[m]
        jac[j, 3 + i] = h * a[m]


@njit(**INLINE)
def damp3d(x, xv, con, el, n, strain, st):
    """Point stack of the Kelvin-Voigt force of one spatial element (BeamElement.damping)."""
    p = 2.0 if strain == ELASTIC_LINE else 3.0
    jac = np.empty((3, 6))
    for gq in range(n):
        a, b, va, vb = x[gq, :3], x[n + gq, :3], xv[gq, :3], xv[n + gq, :3]
        _, fe = axial3d(a[0], a[1], a[2], strain)
        g = a[0] * a[0] + a[1] * a[1] + a[2] * a[2]
        h = inverse_power(g, strain)
        h1 = -0.5 * p * h / g
        jacobian3d(a, b, h, h1, jac)
        e_dot = fe * (a[0] * va[0] + a[1] * va[1] + a[2] * va[2])
        axial = con[4, el, gq] * e_dot
        for c in range(6):
            st[gq if c < 3 else n + gq, c % 3] = 0.0
        for i in range(3):
            k_dot = 0.0
            for j in range(3):
                k_dot += jac[i, j] * va[j] + jac[i, 3 + j] * vb[j]
            w = con[5, el, gq] * k_dot
            for c in range(3):
                st[gq, c] += w * jac[i, c]
                st[n + gq, c] += w * jac[i, 3 + c]
        for c in range(3):
            st[gq, c] += axial * (fe * a[c])


@njit(**INLINE)
def gather(index, nodal, el, width, e):
    """``e[j, :width] = nodal[index[el, j], :width]``: one element's nodal rows."""
    for j in range(4):
        row = index[el, j]
        for c in range(width):
            e[j, c] = nodal[row, c]


@njit(**INLINE)
def slopes(G, el, nr, dim, e, x):
    """``x[:nr] = G[el] @ e[:, :dim]``: ``r'`` and ``r''`` at the points."""
    for r in range(nr):
        for c in range(dim):
            s = 0.0
            for j in range(4):
                s += G[el, r, j] * e[j, c]
            x[r, c] = s


@njit(**INLINE)
def add_elastic_inertia(G, mass, dof_index, el, nr, st, e, dim, out):
    """``out[dofs] += G[el]^T st + M_e acc_e`` (``acc_e``: ``e[:, dim:2 dim]``)."""
    for j in range(4):
        for c in range(dim):
            s = 0.0
            for r in range(nr):
                s += G[el, r, j] * st[r, c]
            for k in range(4):
                s += mass[el, j, k] * e[k, dim + c]
            out[dof_index[el, j * dim + c]] += s


@njit(**INLINE)
def element_forces(dim, strain, curved, n, mass, G, index, dof_index, con, nodal, out,
                   scratch):
    """:func:`fused_force` with ``dim`` and ``n`` literals of the caller (the loops unroll)."""
    x, st, e = scratch[0], scratch[1], scratch[2]
    for el in range(G.shape[0]):
        gather(index, nodal, el, 2 * dim, e)
        slopes(G, el, 2 * n, dim, e, x)
        if dim == 2:
            stack2d(x, con, el, n, strain, curved, st)
        else:
            stack3d(x, con, el, n, strain, st)
        add_elastic_inertia(G, mass, dof_index, el, 2 * n, st, e, dim, out)


@njit(**JIT)
def fused_force(dim, strain, curved, n, mass, G, index, dof_index, con, nodal, out, scratch):
    """``out += M acc + dU/dq`` of every element, nodal rows ``[q | acc]`` (2 n_nodes, 2 dim).

    ``mass`` (n_elements, 4, 4): the element mass matrices of one component (the
    inertia ``M_e acc_e``, constant in ANCF); ``G`` (n_elements, 2 n, 4): the rows ``r'``
    and ``r''`` at the ``n`` points; ``scratch`` (3, >= 2 n, >= 2 dim) working memory.
    """
    if dim == 2 and n == N_GAUSS:  # literals: the inlined loops unroll
        element_forces(2, strain, curved, N_GAUSS, mass, G, index, dof_index, con, nodal,
                       out, scratch)
    elif dim == 2:
        element_forces(2, strain, curved, n, mass, G, index, dof_index, con, nodal, out,
                       scratch)
    elif n == N_GAUSS:
        element_forces(3, strain, curved, N_GAUSS, mass, G, index, dof_index, con, nodal,
                       out, scratch)
    else:
        element_forces(3, strain, curved, n, mass, G, index, dof_index, con, nodal, out,
                       scratch)


@njit(**JIT)
def damping_force(dim, strain, n, G, index, dof_index, con, nodal, vrows, out):
    """``out += C(q) v`` of every element (``nodal[:, :dim]`` = q rows, ``vrows`` = v rows)."""
    ne = G.shape[0]
    x = np.empty((2 * n, dim))
    xv = np.empty((2 * n, dim))
    st = np.empty((2 * n, dim))
    e = np.empty((4, dim))
    for el in range(ne):
        points(G, index, nodal, el, 0, dim, e, x)
        points(G, index, vrows, el, 0, dim, e, xv)
        if dim == 2:
            damp2d(x, xv, con, el, n, strain, st)
        else:
            damp3d(x, xv, con, el, n, strain, st)
        add_force(G, dof_index, el, st, dim, out)
