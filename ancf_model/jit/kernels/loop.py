"""The compiled generalized-alpha step loop.

One call runs the steps to ``times[i], times[i+1], ...`` exactly as
:meth:`GeneralizedAlpha._attempt` and ``_newton`` do (predictor, modified
Newton with the same convergence and refactorization rules, Newmark
update, the work of loads and drives, and the refactorizations: the
iteration matrix of :mod:`.tangent` and the band Cholesky of :mod:`.parts`),
until every step is done or a step fails.  A matrix that is not finite or
not positive definite is left to the caller (the numpy code of
:mod:`ancf_model.solvers.linear`, its dense LU or its error): the loop returns
NEED_FACTOR and then resumes where it stopped, mid-Newton, from the counters
in ``ints`` / ``flts`` and the arrays of ``wk``.

For a failed step the caller needs the factorization held when the step
began: the loop keeps a copy of the factor it overwrites first in a step
(``tan``'s ``prev`` arrays).  Factorizations are numbered (``ints[I_SEQ]``,
shared with the caller's) so that the caller finds the latest one made
before a step.

The residual is that of :func:`ancf_model.system.dynamic_residual` minus
the external force, in the same order of terms: elements (fused inertia
and elastic force), element damping, point masses, springs, loads.
"""
import math

import numpy as np
from numba import njit

from . import elements, parts, tangent
from .borrow import borrowed
from .options import JIT

#: return codes of :func:`run`
DONE, NEED_FACTOR, FAILED = 0, 1, 2
#: failure codes (``ints[I_FAIL]``)
NOT_CONVERGED, NOT_FINITE = 1, 2
#: slots of ``ints``: step index, phase (0: predictor due), Newton iteration, fresh factor,
#: Newton iterations, accepted steps, factor kind (0 none, 1 band Cholesky, 2 dense LU),
#: failure code, factor kind at the start of the current step, states recorded
I_STEP, I_PHASE, I_K, I_FRESH, I_NEWTON, I_STEPS, I_FACTOR, I_FAIL, I_FSTART, I_REC = range(10)
#: more slots of ``ints``: factorizations made by the loop, the next factorization's
#: number, number and step of the loop's factor (-1: none), of its kept previous one
I_NFACT, I_SEQ, I_CSEQ, I_CSTEP, I_PSEQ, I_PSTEP = range(10, 16)
N_INTS = 16
#: slots of ``flts``: time, work, previous correction (-1: none), step of the factor,
#: step of the kept previous factor
F_T, F_WORK, F_PREV, F_FH, F_PH = range(5)
#: slots of ``cfg``: dimension, strain model, curved, Gauss points, element damping,
#: spring damping, any damping, max Newton iterations, prescribed motion, load stiffness
#: (held q-dependent loads: the caller factors, its matrix has their load stiffness)
(C_DIM, C_STRAIN, C_CURVED, C_NGAUSS, C_EDAMP, C_SDAMP, C_DAMPED, C_MAXIT, C_DRIVE,
 C_LOADK) = range(10)
#: slots of ``fcfg``: alpha_m, alpha_f, gamma, beta, Newton tolerance [m], refactor rate
G_AM, G_AF, G_GAMMA, G_BETA, G_TOL, G_RATE = range(6)


@njit(**JIT)
def residual(cfg, elem, prt, nodal, vrows, ext, torque, pressure, dependent, r, tmp,
             scratch):
    """``r = M a + Q_int(q, v) - Q_ext`` at nodal rows ``[q | a]`` and velocities ``vrows``
    (n_nodes, dim) (``scratch``: the element kernels' working memory)."""
    dim, n = cfg[C_DIM], cfg[C_NGAUSS]
    mass_e, G, index, dof_index, con, sw = elem
    r[:] = 0.0
    elements.force(dim, cfg[C_STRAIN], cfg[C_CURVED] != 0, n, mass_e, G, index, dof_index,
                   con, nodal, r, scratch)
    damped = cfg[C_DAMPED] != 0
    if damped and cfg[C_EDAMP] != 0:
        tmp[:] = 0.0
        elements.damping_force(dim, cfg[C_STRAIN], n, G, index, dof_index, con, nodal,
                               vrows, tmp)
        r += tmp
    mass_nodes, masses, sp_nodes, others, anchors, k, c, rest, d0 = prt
    parts.point_masses(dim, mass_nodes, masses, nodal, r)
    if sp_nodes.size:
        tmp[:] = 0.0
        parts.springs(dim, sp_nodes, others, anchors, k, c, rest, d0, nodal, vrows,
                      damped and cfg[C_SDAMP] != 0, tmp)
        r += tmp
    r -= ext
    if dependent:
        elements.dependent_force(dim, torque, sw, pressure, G, index, dof_index, con, nodal,
                                 r, -1.0)


@njit(**JIT)
def predictor(cfg, fcfg, h, i, drive, state, wk):
    """Predicted ``u = 0``, averaged rows ``base = [q_m | a_m]`` and ``vm0`` of a step."""
    dim = cfg[C_DIM]
    q, v, a = state
    u, base, nodal, vm, vm0, pred = wk[0], wk[1], wk[2], wk[3], wk[4], wk[5]
    af, am = fcfg[G_AF], fcfg[G_AM]
    for row in range(base.shape[0]):
        for c in range(dim):
            j = row * dim + c
            pred[j] = h * v[j] + (0.5 * h * h) * a[j]
            vm0[j] = v[j] + ((1 - af) * h) * a[j]
            base[row, c] = q[j] + (1 - af) * pred[j]
            base[row, dim + c] = a[j]
            u[j] = 0.0
    if cfg[C_DRIVE] != 0:
        p, dq, dv, da = drive
        for m in range(p.size):
            j = p[m]
            base[j // dim, j % dim] = (1 - af) * dq[i, m] + af * q[j]
            vm0[j] = (1 - af) * dv[i, m] + af * v[j]
            base[j // dim, dim + j % dim] = (1 - am) * da[i, m] + am * a[j]
    nodal[:] = base
    vm[:] = vm0


@njit(**JIT)
def correct(cfg, fcfg, h, fac, tmap, ints, wk):
    """One Newton correction: solve, update ``u``, the rows and ``vm``; returns ``max |dz|``."""
    dim = cfg[C_DIM]
    u, base, nodal, vm, vm0, r, z = wk[0], wk[1], wk[2], wk[3], wk[4], wk[6], wk[7]
    free_rows, target, coef = tmap[0], tmap[1], tmap[2]
    parts.reduce(free_rows, target, coef, r, z)
    for j in range(z.size):
        z[j] = -z[j]
    if ints[I_FACTOR] == 1:
        parts.band_solve(fac[3], z)
    else:
        parts.lu_solve(fac[1], fac[2], z)
    parts.add_lifted(free_rows, target, coef, z, u)
    af, am, gamma, beta = fcfg[G_AF], fcfg[G_AM], fcfg[G_GAMMA], fcfg[G_BETA]
    s0, s1 = 1 - af, (1 - am) / (beta * h * h)
    c_vel = (1 - af) * gamma / (beta * h)
    for row in range(base.shape[0]):
        for c in range(dim):
            j = row * dim + c
            nodal[row, c] = base[row, c] + u[j] * s0
            nodal[row, dim + c] = base[row, dim + c] + u[j] * s1
            vm[j] = vm0[j] + c_vel * u[j]
    err = 0.0
    for j in range(z.size):
        e = abs(z[j])
        if e > err:
            err = e
        elif e != e:  # nan: as numpy's max, the maximum is nan
            return e
    return err


@njit(**JIT)
def accept(cfg, fcfg, h, i, elem, prt, tmap, loads, drive, state, wk, flts):
    """The Newmark update of an accepted step and the work of the loads and drives."""
    q, v, a = state
    u, nodal, pred, r, tmp = wk[0], wk[2], wk[5], wk[6], wk[8]
    ext, applied, has_applied, torque, dependent, pressure = loads
    li = i if ext.shape[0] > 1 else 0
    vrows = wk[10]
    for j in range(q.size):
        pred[j] += u[j]  # pred is now the total change of q
    work = 0.0
    if cfg[C_DRIVE] != 0:
        p, dq = drive[0], drive[1]
        for m in range(p.size):
            pred[p[m]] = dq[i, m] - q[p[m]]
        residual(cfg, elem, prt, nodal, vrows, ext[li], torque[li], pressure[li],
                 dependent[li] != 0, r, tmp, wk[9])
        for m in range(p.size):
            work += r[p[m]] * pred[p[m]]
    if has_applied[li] != 0:
        work += np.dot(applied[li], pred)
    if dependent[li] != 0:
        tmp[:] = 0.0
        _, G, index, dof_index, con, sw = elem
        elements.dependent_force(cfg[C_DIM], torque[li], sw, pressure[li], G, index,
                                 dof_index, con, nodal, tmp, 1.0)
        work += np.dot(tmp, pred)
    gamma, beta = fcfg[G_GAMMA], fcfg[G_BETA]
    cq, cv = 1.0 / (beta * h * h), gamma / (beta * h)
    for j in range(q.size):
        q[j] = q[j] + pred[j]
        v[j] = v[j] + h * a[j] + cv * u[j]
        a[j] = a[j] + cq * u[j]
    if cfg[C_DRIVE] != 0:
        p, dq, dv, da = drive
        for m in range(p.size):
            q[p[m]], v[p[m]], a[p[m]] = dq[i, m], dv[i, m], da[i, m]
    flts[F_WORK] += work


@njit(**JIT)
def factor(cfg, fcfg, h, i, elem, prt, tan, fac, wk, ints, flts) -> bool:
    """Factor the iteration matrix at the iterate ``wk[2]`` into ``fac[0]``; False (and
    no factor of the loop's) when it is not finite or not positive definite, or when
    held q-dependent loads add their load stiffness (``cfg[C_LOADK]``)."""
    if cfg[C_LOADK] != 0:
        return False
    c, prev, q, pq = fac[0], tan[7], tan[8], tan[9]
    if ints[I_CSEQ] >= 0 and ints[I_CSTEP] < i:  # held when step i began: keep a copy
        prev[:, :] = c
        pq[:] = q
        ints[I_PSEQ], ints[I_PSTEP], flts[F_PH] = ints[I_CSEQ], ints[I_CSTEP], flts[F_FH]
    ints[I_CSEQ] = -1
    nodal = wk[2]
    law = (cfg[C_DIM], cfg[C_STRAIN], cfg[C_NGAUSS], cfg[C_EDAMP], cfg[C_DAMPED])
    if not (tangent.iteration_matrix(law, fcfg, h, elem, prt, tan, nodal, c)
            and parts.band_cholesky(c)):
        return False
    parts.solve_table(c, fac[3])
    dim = cfg[C_DIM]
    for row in range(nodal.shape[0]):
        for x in range(dim):
            q[row * dim + x] = nodal[row, x]
    ints[I_CSEQ], ints[I_CSTEP], ints[I_SEQ] = ints[I_SEQ], i, ints[I_SEQ] + 1
    ints[I_NFACT] += 1
    ints[I_FACTOR], ints[I_FRESH], flts[F_PREV], flts[F_FH] = 1, 1, -1.0, h
    return True


@njit(**JIT)
def newton(cfg, fcfg, h, i, elem, prt, tmap, loads, tan, fac, wk, ints, flts):
    """Iterate from the current counters; DONE when converged, else NEED_FACTOR/FAILED."""
    ext, torque, dependent, pressure = loads[0], loads[3], loads[4], loads[5]
    li = i if ext.shape[0] > 1 else 0
    tol = fcfg[G_TOL]
    while ints[I_K] < cfg[C_MAXIT]:
        if ints[I_FACTOR] == 0 or abs(h - flts[F_FH]) > 1e-9 * h:
            if not factor(cfg, fcfg, h, i, elem, prt, tan, fac, wk, ints, flts):
                return NEED_FACTOR
        residual(cfg, elem, prt, wk[2], wk[10], ext[li], torque[li], pressure[li],
                 dependent[li] != 0, wk[6], wk[8], wk[9])
        err = correct(cfg, fcfg, h, fac, tmap, ints, wk)
        ints[I_NEWTON] += 1
        ints[I_K] += 1
        if not math.isfinite(err):
            ints[I_FAIL] = NOT_FINITE
            return FAILED
        prev, fresh = flts[F_PREV], ints[I_FRESH] != 0
        rate = err / prev if prev >= 0.0 else -1.0
        has_rate = prev >= 0.0
        if err <= tol or (has_rate and rate < 1.0 and rate / (1.0 - rate) * err <= tol):
            if has_rate and rate > fcfg[G_RATE] and not fresh:
                ints[I_FACTOR] = 0  # slow contraction: refactor next step
            return DONE
        if has_rate and rate > 0.5:
            if fresh and rate > 1.0:
                break
            if not fresh:
                ints[I_FACTOR] = 0  # refactor at the current iterate
        flts[F_PREV] = err
    ints[I_FAIL] = NOT_CONVERGED
    return FAILED


@njit(**JIT)
def record(i, state, rec, ints, flts):
    """After the step to ``times[i]``: keep ``t, q, v`` and the work if ``keep[i]``."""
    keep, rt, rq, rv, rw = rec
    if keep[i] == 0:
        return
    k = ints[I_REC]
    rt[k], rw[k] = flts[F_T], flts[F_WORK]
    rq[k, :] = state[0]
    rv[k, :] = state[1]
    ints[I_REC] = k + 1


@njit(**JIT)
def steps(cfg, fcfg, times, elem, prt, tmap, loads, drive, tan, fac, state, wk, rec, ints,
          flts):
    """Steps to ``times[ints[I_STEP]:]``; returns DONE, NEED_FACTOR or FAILED (see module).

    ``rec = (keep, t, q, v, work)``: the states after the steps ``i`` with ``keep[i]``
    are written to the next rows of ``t, q, v, work`` (the output of a simulation).
    """
    if ints[I_FACTOR] == 1:  # a band factor from the caller: its table
        parts.solve_table(fac[0], fac[3])
    while ints[I_STEP] < times.size:
        i = ints[I_STEP]
        h = times[i] - flts[F_T]
        if ints[I_PHASE] == 0:
            predictor(cfg, fcfg, h, i, drive, state, wk)
            ints[I_FSTART] = ints[I_FACTOR]
            ints[I_PHASE], ints[I_K], ints[I_FRESH], flts[F_PREV] = 1, 0, 0, -1.0
        code = newton(cfg, fcfg, h, i, elem, prt, tmap, loads, tan, fac, wk, ints, flts)
        if code != DONE:
            if code == FAILED:
                ints[I_PHASE] = 0
            return code
        accept(cfg, fcfg, h, i, elem, prt, tmap, loads, drive, state, wk, flts)
        flts[F_T] = times[i]
        record(i, state, rec, ints, flts)
        ints[I_STEPS] += 1
        ints[I_STEP] += 1
        ints[I_PHASE] = 0
    return DONE


@njit(**JIT)
def run(cfg, fcfg, times, mass_e, G, index, dof_index, con, sw, mass_nodes, masses,
        sp_nodes, others, anchors, k, c, rest, d0, free_rows, target, coef, ext, applied,
        has_applied, torque, dependent, pressure, p, dq, dv, da, mass_band, band_sel,
        band_coef, band_flat, blocks, kband, cband, prev_c, fac_q, prev_q, fac_c, fac_lu,
        fac_piv, fac_w, q, v, a, u, base, nodal, vm, vm0, pred, r, z, tmp, scratch, vrows,
        keep, rec_t, rec_q, rec_v, rec_w, ints, flts):
    """:func:`steps` with its groups of arguments flattened (numba's dispatcher types
    arrays quickly, tuples slowly), on borrowed views of them (:mod:`.borrow`).
    ``mass_e`` (n_elements, m, m): the element mass matrices of one component."""
    b = borrowed
    return steps(b(cfg), b(fcfg), b(times),
                 (b(mass_e), b(G), b(index), b(dof_index), b(con), b(sw)),
                 (b(mass_nodes), b(masses), b(sp_nodes), b(others), b(anchors), b(k), b(c),
                  b(rest), b(d0)),
                 (b(free_rows), b(target), b(coef)),
                 (b(ext), b(applied), b(has_applied), b(torque), b(dependent), b(pressure)),
                 (b(p), b(dq), b(dv), b(da)),
                 (b(mass_band), b(band_sel), b(band_coef), b(band_flat), b(blocks), b(kband),
                  b(cband), b(prev_c), b(fac_q), b(prev_q)),
                 (b(fac_c), b(fac_lu), b(fac_piv), b(fac_w)), (b(q), b(v), b(a)),
                 (b(u), b(base), b(nodal), b(vm), b(vm0), b(pred), b(r), b(z), b(tmp),
                  b(scratch), b(vrows)),
                 (b(keep), b(rec_t), b(rec_q), b(rec_v), b(rec_w)),
                 b(ints), b(flts))


@njit(**JIT)
def factorize(cfg, fcfg, h, mass_e, G, index, dof_index, con, sw, mass_nodes, masses,
              sp_nodes, others, anchors, k, c, rest, d0, mass_band, band_sel, band_coef,
              band_flat, blocks, kband, cband, nodal, fac_c) -> bool:
    """The loop's factorization (:func:`factor`) of the iteration matrix at ``nodal``'s rows
    into ``fac_c``, alone (a stepper's state taken back); False as :func:`factor`."""
    law = (cfg[C_DIM], cfg[C_STRAIN], cfg[C_NGAUSS], cfg[C_EDAMP], cfg[C_DAMPED])
    tan = (mass_band, band_sel, band_coef, band_flat, blocks, kband, cband)
    return (tangent.iteration_matrix(law, fcfg, h, (mass_e, G, index, dof_index, con, sw),
                                     (mass_nodes, masses, sp_nodes, others, anchors, k, c,
                                      rest, d0), tan, nodal, fac_c)
            and parts.band_cholesky(fac_c))
