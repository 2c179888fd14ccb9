"""The compiled path's driver: a :class:`GeneralizedAlpha`'s steps in one compiled call.

:class:`CompiledSteps` turns the model and the loads into the flat arrays of
:func:`ancf_model.jit.kernels.loop.run` once, evaluates what Python must (time
functions of loads and prescribed motion, each at the times the numpy path
evaluates them), factors the iteration matrix with the numpy code when the
loop cannot (a matrix that is not finite or not positive definite: the numpy
path's LU or its error) and keeps the stepper's state, counters and held
factorization as the numpy path leaves them.
"""
import numpy as np

from ..elements.plate import PlateElement
from ..loads import same_loads
from ..solvers import linear
from ..state import State
from . import CompileFailed, call, kernel_package

beams = loop = None  # the kernel modules, bound by _bind (importing them imports numba)


def _bind():
    """Bind the kernel modules of :func:`ancf_model.jit.kernel_package` (once)."""
    global beams, loop
    if loop is None:
        package = kernel_package()
        beams, loop = package.beams, package.loop

_I = np.int64
#: the elements of the beam kernels (:mod:`ancf_model.jit.kernels.beams`); the plate
#: kernels (:mod:`ancf_model.jit.kernels.plates`) take every Kirchhoff PlateElement
BEAMS = ("beam2d", "beam3d")


def plate(model) -> bool:
    """Whether the model's elements are Kirchhoff plates (rectangles or triangles)."""
    return isinstance(model.element, PlateElement)


def _floats(x):
    return np.ascontiguousarray(x, dtype=np.float64)


def _ints(x):
    return np.ascontiguousarray(x, dtype=_I)


def component_mass(model) -> np.ndarray:
    """The element mass matrices of one component (n_elements, m, m): ``mass_elements``
    is this times the ``dim`` x ``dim`` identity, for beams and plates alike."""
    d = model.dim
    return _floats(model.mass_elements[:model.n_elements, 0::d, 0::d])


def element_arrays(model) -> tuple:
    """``(mass, G, element_index, dof_index, constants, unused)`` of a beam model, ``mass``
    (n_elements, 4, 4) the element mass matrices of one component; of a plate model
    ``(mass, G, element_index, dof_index, constants, S w)`` (see :func:`plate_arrays`)."""
    _bind()
    c = model.constants
    if plate(model):
        return plate_arrays(model)
    con = np.stack([_floats(np.broadcast_to(model.eps0 if k == "eps0" else model.k0
                                            if k == "k0" else c[k], model.w.shape))
                    for k in beams.CONSTANTS])
    return (component_mass(model), _floats(model.G), _ints(model.element_index),
            _ints(model.dof_index), _floats(con), np.zeros((1, 1, 1)))


def plate_arrays(model) -> tuple:
    """``(mass, G, element_index, dof_index, constants, S w)`` of a Kirchhoff plate model:
    ``mass`` (n_elements, m, m) the element mass matrices of one component
    (:func:`component_mass`), ``constants``
    (n_elements, n, N_ROWS, 3) as :mod:`ancf_model.jit.kernels.plates` reads them, ``S w``
    (n_elements, n, m) the shape functions times the parameter weights (the pressure's
    quadrature, :func:`ancf_model.plate_loads.pressure_force`)."""
    c = model.constants
    con = np.concatenate((c["dm_w"], c["db_w"], c["mu_dm_w"], c["mu_db_w"],
                          model.eps0[:, :, None], model.k0[:, :, None]), axis=2)
    sw = model.S * model.element.parameter_weights(model.mesh)[:, :, None]
    return (component_mass(model), _floats(model.G),
            _ints(model.element_index), _ints(model.dof_index), _floats(con), _floats(sw))


class CompiledFactor(linear.BandedFactor):
    """A band Cholesky factor (LAPACK upper band storage) made by the compiled loop."""

    #: the held q-dependent loads whose load stiffness it has: none (those the numpy code
    #: factors, see GeneralizedAlpha._iteration_factor)
    loads = None

    def __init__(self, c: np.ndarray):  # (not super().__init__: ``c`` is factored)
        self.cholesky, self._c = True, c


def tangent_arrays(stepper) -> tuple:
    """``(mass band, band sel, coef, flat, blocks, K band, C band, prev factor, factor q,
    prev q)``: the iteration matrix's constants and working memory of the loop."""
    mdl = stepper.model
    p, n_e = mdl.pattern, mdl.element.element_dofs
    band = (p.u + 1, p.n_red)
    return (_floats(stepper._mass_band), _ints(p.sel[p.band_sel]), _floats(p.coef[p.band_sel]),
            _ints(p.band_flat), np.zeros((mdl.block_dofs.shape[0], n_e, n_e)),
            np.zeros(band), np.zeros(band), np.zeros(band), np.zeros(mdl.n_dof),
            np.zeros(mdl.n_dof))


def part_arrays(model) -> tuple:
    """Point masses and springs of :class:`ancf_model.attachments.Parts` as arrays."""
    p, d = model.parts, model.dim
    return (_ints(p.mass_nodes), _floats(p.masses), _ints(p.nodes), _ints(p.others),
            _floats(p.anchors.reshape(-1, d)), _floats(p.k), _floats(p.c), _floats(p.rest),
            _floats(p.d0.reshape(-1, d)))


class CompiledSteps:
    """Runs steps of ``stepper`` (a :class:`GeneralizedAlpha`) on the compiled loop."""

    def __init__(self, stepper):
        from ..solvers.dynamics import REFACTOR_RATE, coefficients
        _bind()
        mdl, self.stepper = stepper.model, stepper
        d = mdl.dim
        #: the kind of model, for :func:`ancf_model.jit.call`: its loop's argument types
        self.key = "plates" if plate(mdl) else "beams"
        self.cfg = _ints([d, beams.GREEN if mdl.strain == "green" else beams.ELASTIC_LINE,
                          mdl.constants["curved"], mdl.element.n_gauss,
                          mdl.constants["damped"], np.any(mdl.parts.c > 0.0),
                          stepper._damped, stepper.max_iter, bool(mdl.prescribed), 0])
        self._coefficients = coefficients
        self.fcfg = _floats([0.0, 0.0, 0.0, 0.0, stepper.newton_tol * mdl.length,
                             REFACTOR_RATE])
        self.elem, self.prt = element_arrays(mdl), part_arrays(mdl)
        self.tan = tangent_arrays(stepper)
        self.c = np.zeros_like(self.tan[5])  # the factor the loop solves with
        self.w = np.zeros((2, self.c.shape[1], self.c.shape[0]))  # its solve table
        rows = mdl.free_rows
        self.tmap = (_ints(rows), _ints(mdl.target), _floats(mdl.coef))
        n = mdl.n_dof
        vm = np.zeros(n)
        self.wk = (np.zeros(n), np.zeros((n // d, 2 * d)), np.zeros((n // d, 2 * d)), vm,
                   np.zeros(n), np.zeros(n), np.zeros(n), np.zeros(mdl.n_red), np.zeros(n),
                   np.zeros((3, max(2 * mdl.element.n_gauss, 4), 2 * d)),
                   vm.reshape(n // d, d))  # the velocities' rows: a view of vm
        self.ints, self.flts = np.zeros(loop.N_INTS, dtype=_I), np.zeros(5)
        self._packed = (None, None)
        #: per-call constants: the coefficients' rho_inf, the unkept record buffers by
        #: the number of targets, the (unused) LU arrays of a band Cholesky factor
        self._rho_inf, self._unkept = None, {}
        self._no_lu = (np.zeros((1, 1)), np.zeros(1, dtype=_I))
        self.no_drive = (_ints(mdl.prescribed_dofs), np.zeros((0, 0)), np.zeros((0, 0)),
                         np.zeros((0, 0)))

    def iteration_factor(self, q, h, rho_inf, held=None):
        """The factorization the loop makes at ``q`` [m, 1] for the step ``h`` [s] (for
        :meth:`GeneralizedAlpha.import_state`: the state continues as it would have); the
        numpy path's (LU, or LinAlgError) where the loop would leave it to that, as with
        held q-dependent loads ``held`` (their load stiffness)."""
        st, d = self.stepper, self.stepper.model.dim
        if held is not None:
            return st._iteration_factor(q, h, rho_inf, held)
        fcfg = self.fcfg.copy()
        fcfg[:4] = self._coefficients(rho_inf)
        nodal = np.zeros_like(self.wk[2])
        nodal[:, :d] = np.reshape(q, (-1, d))
        c = np.zeros_like(self.c)
        try:
            ok = call(loop.factorize, (self.cfg, fcfg, float(h), *self.elem, *self.prt,
                                       *self.tan[:7], nodal, c), self.key)
        except CompileFailed as err:  # the numpy path from now on, as _compiled does
            st._jit, st.path, st.jit_reason = None, "numpy", str(err)
            ok = False
        return CompiledFactor(c) if ok else st._iteration_factor(q, h, rho_inf, held)

    def _loads(self, targets):
        """Step loads and drive of ``targets``: ``(loads, drive, values, n_ok)``.

        ``n_ok`` targets have valid inputs (the stepper's ``message`` says why the
        next has none); ``values[k]`` are the nodal loads at ``targets[k]``.  Time
        functions are called at the times the numpy path calls them.
        """
        st, mdl = self.stepper, self.stepper.model
        af, timed = self.fcfg[loop.G_AF], st.loading.time_dependent
        earlier = st._loads_at(st.state.t)
        steps, drives, values = [], [], []
        for t in (targets if timed or mdl.prescribed else targets[:1]):
            inputs = st._inputs_at(t)
            if inputs is None:
                break
            values.append(inputs[0])
            if timed or not steps:
                steps.append(st.loading.step(earlier, inputs[0], af))
            if timed:
                earlier = inputs[0]
            if inputs[1] is not None:
                drives.append(inputs[1])
        if not values:
            return None, None, values, 0
        n_ok = len(values) if timed or mdl.prescribed else len(targets)
        if len(steps) == 1 and steps[0] is self._packed[0]:  # constant loads: packed once
            return self._packed[1], self._drive(drives), values, n_ok
        packed = self._pack(steps)
        if len(steps) == 1:
            self._packed = (steps[0], packed)
        return packed, self._drive(drives), values, n_ok

    def _pack(self, steps):
        """The compiled loop's load tuple from :class:`~ancf_model.loads.StepLoads`."""
        n, zero = self.stepper.model.n_dof, np.zeros(self.stepper.model.n_dof)
        ext = np.array([s.external for s in steps])
        applied = np.array([zero if s.applied is None else s.applied for s in steps])
        has = _ints([s.applied is not None for s in steps])
        tq = np.array([s.values.torques for s in steps], dtype=float).reshape(len(steps), -1)
        tq = tq.reshape(len(steps), self.stepper.model.n_nodes, -1)
        dep = _ints([s.dependent for s in steps])
        pressure = _floats([float(s.values.pressure) for s in steps])
        return _floats(ext.reshape(-1, n)), _floats(applied), has, _floats(tq), dep, pressure

    def _drive(self, drives):
        if not drives:
            return self.no_drive
        return (self.no_drive[0], *(_floats([d[k] for d in drives]) for k in range(3)))

    def _factor_arrays(self):
        """``(c, lu, piv, w)`` of the stepper's held factor and its kind (0: none); a band
        Cholesky factor is copied into the loop's ``c`` (the loop makes its solve table
        ``w``)."""
        f = self.stepper._factor
        empty = self._no_lu
        if f is None:
            return (self.c, *empty, self.w), 0
        if f.cholesky:
            self.c[:] = f._c
            return (self.c, *empty, self.w), 1
        return (self.c, _floats(f._lu[0]), _ints(f._lu[1]), self.w), 2

    def run(self, targets, keep=None) -> int:
        """Steps to each of ``targets`` (increasing times [s]) in turn.

        Returns the number of steps accepted; fewer than ``len(targets)`` when the
        next one failed (``stepper.message`` says why, the state is that of the last
        accepted step).  ``keep`` (bool per target, optional): the states after those
        steps are kept, :attr:`records` ``(t, q, v, work)`` of the last call.
        """
        st, ints, flts = self.stepper, self.ints, self.flts
        if st.rho_inf != self._rho_inf:  # import_state may change rho_inf
            self.fcfg[:4], self._rho_inf = self._coefficients(st.rho_inf), st.rho_inf
        s, held = st.state, st.loading.held_dependent()
        if st._factor is not None and not same_loads(st._factor.loads, held):
            st._factor = None  # as GeneralizedAlpha._attempt: not the loads' stiffness now
        self.cfg[loop.C_LOADK] = held is not None
        ints[:] = 0
        ints[loop.I_CSEQ] = ints[loop.I_PSEQ] = -1
        fac, ints[loop.I_FACTOR] = self._factor_arrays()
        flts[:] = (s.t, st.work, -1.0, st._factor_h, 0.0)
        self._made = [(-1, -1, (st._factor, st._factor_q, st._factor_h))]
        self._fstart = ints[loop.I_FACTOR]
        loads, drive, values, n_ok = self._loads(targets)
        self.records, self.done = [], 0
        if n_ok == 0:
            return 0
        times = _floats(targets[:n_ok])
        state = (s.q.copy(), s.v.copy(), s.a.copy())
        rec = self._buffers(keep, n_ok, s.q.size)
        while True:
            code = call(loop.run, (self.cfg, self.fcfg, times, *self.elem, *self.prt,
                                   *self.tmap, *loads, *drive, *self.tan, *fac, *state,
                                   *self.wk, *rec, ints, flts), self.key)
            if code != loop.NEED_FACTOR:
                break
            try:
                fac = self._refactor(times, state)
            except ArithmeticError:  # as on the numpy path: step_to reports it
                self._finish(loop.FAILED, times, state, values, rec)
                raise
            if fac is None:
                code = loop.FAILED
                break
        return self._finish(code, times, state, values, rec)

    def _buffers(self, keep, n, n_dof):
        """``(keep, t, q, v, work)`` buffers of the compiled loop for ``n`` targets."""
        if keep is None:  # nothing kept: no row is written, the buffers can be shared
            if n not in self._unkept:
                self._unkept[n] = (np.zeros(n, dtype=_I), np.zeros(0), np.zeros((0, n_dof)),
                                   np.zeros((0, n_dof)), np.zeros(0))
            return self._unkept[n]
        flags = _ints(keep[:n])
        m = int(flags.sum())
        return flags, np.zeros(m), np.zeros((m, n_dof)), np.zeros((m, n_dof)), np.zeros(m)

    def _refactor(self, times, state):
        """Factor at the loop's iterate (numpy code: the loop found the matrix not finite
        or not positive definite); None with ``message`` if singular."""
        st, ints, i = self.stepper, self.ints, int(self.ints[loop.I_STEP])
        h = float(times[i] - self.flts[loop.F_T])  # a Python float, as on the numpy path
        q = self.wk[2][:, :st.model.dim].ravel().copy()
        try:
            st._factorize(q, h)
        except np.linalg.LinAlgError as err:
            t = self.flts[loop.F_T]
            st.message = f"iteration matrix is singular at t = {t:.9g} s ({err})"
            st._factor = None
            return None
        fac, ints[loop.I_FACTOR] = self._factor_arrays()
        ints[loop.I_FRESH], self.flts[loop.F_PREV], self.flts[loop.F_FH] = 1, -1.0, h
        self._made.append((i, int(ints[loop.I_SEQ]), (st._factor, st._factor_q, st._factor_h)))
        ints[loop.I_SEQ] += 1
        return fac

    def snapshot_before_failure(self):
        """The stepper's snapshot (``GeneralizedAlpha._snapshot``) as it was before the
        attempt of the last :meth:`run` that failed: its state, and the factorization
        held then (later ones were made by the failed attempt)."""
        st, i, ints, tan = self.stepper, int(self.ints[loop.I_STEPS]), self.ints, self.tan
        made = [(seq, f) for k, seq, f in self._made if k < i]
        for seq, step, c, q, h in ((ints[loop.I_CSEQ], ints[loop.I_CSTEP], self.c, tan[8],
                                    self.flts[loop.F_FH]),
                                   (ints[loop.I_PSEQ], ints[loop.I_PSTEP], tan[7], tan[9],
                                    self.flts[loop.F_PH])):
            if seq >= 0 and step < i:  # the loop's factors made before step i
                made.append((int(seq), (CompiledFactor(c.copy()), q.copy(), float(h))))
        factor, factor_q, factor_h = max(made, key=lambda m: m[0])[1]
        if not self._fstart:
            factor = None
        return st.state, st.work, factor, factor_q, factor_h, st._loads_now

    def _finish(self, code, times, state, values, rec):
        """Copy counters, state, records and factor status back; the failure's message."""
        st, ints, flts = self.stepper, self.ints, self.flts
        done = self.done = int(ints[loop.I_STEPS])
        self.records = [(float(rec[1][k]), rec[2][k], rec[3][k], float(rec[4][k]))
                        for k in range(int(ints[loop.I_REC]))]
        self._fstart = ints[loop.I_FSTART] if code == loop.FAILED else ints[loop.I_FACTOR]
        st.n_newton += int(ints[loop.I_NEWTON])
        st.n_factorizations += int(ints[loop.I_NFACT])
        if ints[loop.I_FACTOR] != 0 and ints[loop.I_CSEQ] >= 0:  # the loop's is the latest
            st._factor = CompiledFactor(self.c.copy())
            st._factor_q, st._factor_h = self.tan[8].copy(), float(flts[loop.F_FH])
        st.n_steps += done
        st.work = float(flts[loop.F_WORK])
        if ints[loop.I_FACTOR] == 0:
            st._factor = None
        if done:
            t = float(times[done - 1])
            st.state = State(t, *state)
            st._loads_now = (t, values[min(done, len(values)) - 1])
        if code == loop.FAILED and ints[loop.I_FAIL]:
            t, h = st.state.t, float(times[done] - st.state.t)
            st.message = (f"Newton iterate is not finite at t = {t:.9g} s"
                          if ints[loop.I_FAIL] == loop.NOT_FINITE else
                          f"Newton did not converge at t = {t:.9g} s with step {h:.3g} s")
        return done  # done < len(targets) with code DONE: invalid inputs (see _loads)


def covered(model, loading) -> str:
    """Why the compiled loop cannot run this model and loading ("" if it can)."""
    name = model.element.name
    if name not in BEAMS and not plate(model):
        return f"{name} elements not compiled"
    if model.linear_solver != "banded":
        return "sparse linear solver (SuperLU) not compiled"
    if loading.edge_moments:  # (set when the Loading is made, never changed after)
        return "edge moments not compiled"
    if model.n_red == 0:
        return "no free coordinates"
    if plate(model) and (len(model.parts) or loading._torques_fn is not None
                           or np.any(loading.torques)):
        return f"point masses, springs and torques on {name} elements not compiled"
    return ""
